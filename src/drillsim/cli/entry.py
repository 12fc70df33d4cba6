"""The entry point of ``drillsim``: run a command, turn what it raises into an exit status."""

from __future__ import annotations

import sys
from collections.abc import Sequence

from drillsim.cli.arguments import print_error
from drillsim.cli.parser import parse_arguments
from drillsim.config import ConfigError


class _Stopped(BaseException):
    """SIGTERM received (a job manager, `scancel`): unwinds like KeyboardInterrupt."""


def _raise_stopped(signum, frame):
    raise _Stopped()


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the exit status (0 ok, 1 failure, 2 bad input,
    130 interrupted by SIGINT, 143 stopped by SIGTERM).

    SIGINT and SIGTERM unwind the command (an output being written is removed, see
    :func:`drillsim.io.files.write_dataset_atomic`) and print one line instead of a traceback.
    """
    import signal
    import threading

    args = parse_arguments(sys.argv[1:] if argv is None else argv)
    from drillsim.model.static import StaticSolveError

    previous = None
    if threading.current_thread() is threading.main_thread():
        previous = signal.signal(signal.SIGTERM, _raise_stopped)
    try:
        return args.run(args)
    except (ConfigError, ValueError) as exc:
        return print_error(str(exc), 2)
    except (StaticSolveError, OSError) as exc:
        return print_error(str(exc), 1)
    except KeyboardInterrupt:
        return print_error("interrupted (SIGINT), nothing written", 128 + signal.SIGINT)
    except _Stopped:
        return print_error("stopped (SIGTERM), nothing written", 128 + signal.SIGTERM)
    finally:
        if previous is not None:
            signal.signal(signal.SIGTERM, previous)
