"""``python -m tuning``: the paper's tuning run (``tuning.paper.command``);
``python -m tuning fit`` tunes any .fis / .fll system to data (``tuning.cli_fit``),
``python -m tuning control`` one on a plant's closed loop (``tuning.cli_control``)."""

import sys


def _main(argv) -> int:
    if argv and argv[0] == "fit":
        from .cli_fit import main

        return main(argv[1:])
    if argv and argv[0] == "control":
        from .cli_control import main

        return main(argv[1:])
    from .paper.command import main

    return main()


sys.exit(_main(sys.argv[1:]))
