# drillsim configuration. SI units throughout (m, s, kg, N, Pa, rad); every key of the
# model: section is optional (a missing key takes the default written here).
# Sources: [paper] Cunha Jr, Soize & Sampaio (2015); [derived]; [choice] ours, see docs/model.md.

model:
  # --- geometry [paper] ---
  length: 100.0                  # L, drillstring length, m
  inner_radius: 0.050            # R_int, m
  outer_radius: 0.080            # R_ext, m
  borehole_radius: 0.095         # R_bh, m (gap R_bh - R_ext = 15 mm)
  # --- material [paper] ---
  density: 7900.0                # rho, kg/m^3
  young_modulus: 203.0e+9        # E, Pa
  poisson_ratio: 0.3             # nu (G = E / (2 (1 + nu)) = 78.08 GPa)
  shear_factor: 0.8571428571428571  # kappa_s = 6/7, Timoshenko shear correction
  gravity: 9.81                  # g, m/s^2, along -z [choice: direction]
  damping: 0.01                  # c, 1/s: [C] = c [M]
  ultimate_tensile_strength: 650.0e+6  # UTS, Pa
  # --- discretisation [paper] ---
  n_elements: 500                # two-node Timoshenko elements, 6 DOF per node (3006 DOF)
  # --- initial state [choice] ---
  initial_state: static          # static (resting on the wall under gravity) | straight
  # --- wall shock and friction, paper eqs. 2-4 [choice: values] ---
  wall:
    stiffness_linear: 1.0e+10    # k_FS1, N/m
    stiffness_cubic: 1.0e+16     # k_FS2, N/m^3
    damping: 1.0e+16             # c_FS, N s/m^4 (force -c_FS |delta|^3 d(delta)/dt)
    friction: 0.3                # mu_FS, pipe/wall Coulomb friction coefficient
    sign_velocity: 1.0e-3        # eps, m/s: sgn(s) regularised as tanh(s / eps)
  # --- nominal bit-rock law, paper eqs. 5-6 [paper] ---
  bit_rock:
    alpha: 400.0                 # alpha_BR, s/m
    gamma: 30.0e+3               # Gamma_BR, bit-rock limit force, N
    mu: 0.4                      # mu_BR, bit-rock friction coefficient
  # --- reduced basis, paper section 2.5 ---
  reduced_basis:
    n_modes: 49                  # lowest normal modes kept [paper]
    cutoff_hz: null              # Hz; if set, keep every mode below it instead of n_modes
    # [choice] static responses to a unit bit force / torque appended to the modes
    # (modes alone converge slowly for the point loads at the bit); [] = the paper's basis
    static_corrections: [bit_force, bit_torque]
