# The finite element model, reduced basis and static state: built once, reused by every cell.


rule model:
    output:
        f"{RESULTS}/model/model.nc",
    params:
        # The whole model section (piped to the command) and the physics source: a change
        # of either rebuilds the model, hence (newer input) reruns every cell.
        config=MODEL_CONFIG,
        config_file=job_config_file(MODEL_CONFIG),
        source=PHYSICS_SOURCE,
    log:
        f"{LOGS}/model.log",
    benchmark:
        f"{RESULTS}/benchmarks/model.tsv"
    threads: 1
    resources:
        mem_mb=memory_mb("model"),
        runtime=fixed_runtime("model"),
    conda:
        CONDA_ENV
    shell:
        "drillsim model {params.config_file} --out {output} > {log} 2>&1"
