"""Write the paper's fuzzy controller (published PSO optimum) as C: paper_flc.h/.c.

Usage: ``python examples/robot_controller/export.py [FOLDER]`` (default: this folder).
"""

import sys
from pathlib import Path

import fuzzyjax as fj

if __name__ == "__main__":
    folder = Path(sys.argv[1]) if len(sys.argv) > 1 else Path(__file__).parent
    system, params = fj.presets.paper_controller()
    for path in fj.io.save_c(system, params, folder, name="paper_flc"):
        print(path)
