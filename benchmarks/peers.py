"""The paper's controller built with the other fuzzy libraries, for the benchmarks.

scikit-fuzzy, simpful and pyfuzzylite each get the same 2-input, 2-output, 25-rule
controller (published peaks, 201-point output grids) as ``fj.presets``.
"""

from __future__ import annotations

import numpy as np

import fuzzyjax as fj

SPEED = ("ZS", "SS", "MS", "FS", "VFS")
YAW = ("LNAV", "MNAV", "ZAV", "MPAV", "LPAV")


def skfuzzy_controller(vector=fj.presets.PUBLISHED_VECTOR):
    """A ``ControlSystemSimulation`` of the paper's controller (scikit-fuzzy)."""
    import skfuzzy as fuzz
    from skfuzzy import control

    a0, a1, a2, a3, a4, b1, b2, b3, b4 = vector
    e_d = control.Antecedent(np.linspace(0.0, 100.0, 10001), "e_d")
    e_theta = control.Antecedent(np.linspace(-180.0, 180.0, 36001), "e_theta")
    speed = control.Consequent(np.linspace(0.0, 20.0, 201), "V")
    yaw = control.Consequent(np.linspace(-180.0, 180.0, 201), "omega")
    u = e_d.universe
    e_d["ZD"] = fuzz.trimf(u, [0.0, 0.0, b1])
    e_d["SD"] = fuzz.trimf(u, [0.0, b1, b2])
    e_d["MD"] = fuzz.trimf(u, [b1, b2, b3])
    e_d["LD"] = fuzz.trimf(u, [b2, b3, b4])
    e_d["VLD"] = fuzz.trapmf(u, [b3, b4, 100.0, 100.0])
    u = e_theta.universe
    e_theta["VNA"] = fuzz.trapmf(u, [-180.0, -180.0, a4, a3])
    e_theta["NA"] = fuzz.trimf(u, [a4, a3, a0])
    e_theta["ZA"] = fuzz.trimf(u, [a3, a0, a1])
    e_theta["PA"] = fuzz.trimf(u, [a0, a1, a2])
    e_theta["VPA"] = fuzz.trapmf(u, [a1, a2, 180.0, 180.0])
    for name, c in zip(SPEED, range(0, 25, 5), strict=True):
        speed[name] = fuzz.trimf(speed.universe, [c - 5.0, c, c + 5.0])
    for name, c in zip(YAW, range(-180, 181, 90), strict=True):
        yaw[name] = fuzz.trimf(yaw.universe, [c - 90.0, c, c + 90.0])
    rules = [
        control.Rule(e_d[d] & e_theta[a], (speed[v], yaw[w]))
        for d, a, v, w in fj.presets.paper_rule_table()
    ]
    return control.ControlSystemSimulation(control.ControlSystem(rules))


def skfuzzy_evaluate(sim, x):
    """Outputs of a scikit-fuzzy simulation, one input row at a time."""
    y = np.empty((len(x), 2))
    for k, (d, a) in enumerate(x):
        sim.input["e_d"] = float(d)
        sim.input["e_theta"] = float(a)
        sim.compute()
        y[k] = sim.output["V"], sim.output["omega"]
    return y


def simpful_controller(vector=fj.presets.PUBLISHED_VECTOR):
    """The paper's controller in simpful (its Mamdani samples 201 points here)."""
    import simpful as sf

    a0, a1, a2, a3, a4, b1, b2, b3, b4 = vector
    system = sf.FuzzySystem(show_banner=False, verbose=False)

    def partition(name, universe, names, peaks):
        lo, hi = universe
        sets = [
            sf.FuzzySet(
                function=sf.Trapezoidal_MF(lo - 1, lo - 1, peaks[0], peaks[1]),
                term=names[0],
            )
        ]
        for i in range(1, len(peaks) - 1):
            sets.append(
                sf.FuzzySet(
                    function=sf.Triangular_MF(*peaks[i - 1 : i + 2]), term=names[i]
                )
            )
        sets.append(
            sf.FuzzySet(
                function=sf.Trapezoidal_MF(peaks[-2], peaks[-1], hi + 1, hi + 1),
                term=names[-1],
            )
        )
        lv = sf.LinguisticVariable(sets, concept=name, universe_of_discourse=[lo, hi])
        system.add_linguistic_variable(name, lv)

    partition("e_d", (0.0, 100.0), fj.presets.DISTANCE_TERMS, [0.0, b1, b2, b3, b4])
    partition(
        "e_theta", (-180.0, 180.0), fj.presets.HEADING_TERMS, [a4, a3, a0, a1, a2]
    )
    for name, names, lo, hi, half in (
        ("V", SPEED, 0.0, 20.0, 5.0),
        ("omega", YAW, -180.0, 180.0, 90.0),
    ):
        centres = np.linspace(lo, hi, 5)
        sets = [
            sf.FuzzySet(function=sf.Triangular_MF(c - half, c, c + half), term=n)
            for n, c in zip(names, centres, strict=True)
        ]
        lv = sf.LinguisticVariable(sets, concept=name, universe_of_discourse=[lo, hi])
        system.add_linguistic_variable(name, lv)
    rules = []
    for d, a, v, w in fj.presets.paper_rule_table():
        premise = f"(e_d IS {d}) AND (e_theta IS {a})"
        rules += [f"IF {premise} THEN (V IS {v})", f"IF {premise} THEN (omega IS {w})"]
    system.add_rules(rules)
    return system


def simpful_evaluate(system, x):
    y = np.empty((len(x), 2))
    for k, (d, a) in enumerate(x):
        system.set_variable("e_d", float(d))
        system.set_variable("e_theta", float(a))
        out = system.Mamdani_inference(["V", "omega"], subdivisions=201)
        y[k] = out["V"], out["omega"]
    return y


def fuzzylite_engine(system, params):
    """The paper's controller in pyfuzzylite, through fuzzyjax's own .fll export."""
    import tempfile
    from pathlib import Path

    import fuzzylite as fl

    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "paper.fll"
        fj.io.save_fll(system, params, path)
        return fl.FllImporter().from_string(path.read_text())


def fuzzylite_evaluate(engine, x):
    d_in, a_in = engine.input_variable("e_d"), engine.input_variable("e_theta")
    v_out, w_out = engine.output_variable("V"), engine.output_variable("omega")
    y = np.empty((len(x), 2))
    for k, (d, a) in enumerate(x):
        d_in.value, a_in.value = float(d), float(a)
        engine.process()
        y[k] = v_out.value, w_out.value
    return y
