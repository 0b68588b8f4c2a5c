"""Every saved file loads back: random systems with random names (non-identifiers,
non-ASCII, keywords, duplicates) through .fis and .fll, exactly, or the save refuses
with a clear error. ``FUZZYJAX_ROUNDTRIP_CASES`` sets the number of systems (default
24; a few thousand for a long run)."""

from __future__ import annotations

import os
from dataclasses import replace

import fuzzylite as fl
import numpy as np
import pytest
from io_systems import FUZZYLITE_ONLY_SHAPES, MATLAB_SHAPES, random_system
from test_io_fll import FLL_DEFUZZIFIERS

import fuzzyjax as fj
from fuzzyjax.io import fis as fisio
from fuzzyjax.io import fll as fllio
from fuzzyjax.io.common import bake, maximum_as
from fuzzyjax.variable import unique_names

CASES = int(os.environ.get("FUZZYJAX_ROUNDTRIP_CASES", "24"))

# Names real files hold, and the ones the formats give a meaning to.
NAMES = (
    "far left",
    "Neg.Big",
    "-200",
    "média",
    "ß",
    "温度",
    "then",
    "and",
    "or",
    "very",
    "not",
    "if",
    "is",
    "with",
    "none",
    "",
    " padded ",
    "%percent",
    "#hash",
    "a,b",
    "(x)",
    "[Input1]",
    "1e3",
    "Inf",
    "tab\there",
    "line\u2028sep",
    "nel\x85",
    "x",
    "x",
)
FILE_BREAKERS = ("it's", "two\nlines", "car\rriage")


def random_name(rng, breakers=False) -> str:
    pool = NAMES + (FILE_BREAKERS if breakers else ())
    name = pool[int(rng.integers(len(pool)))]
    if rng.random() < 0.3:
        name += pool[int(rng.integers(len(pool)))]
    return name


def renamed(rng, system, breakers=False):
    """``system`` with random variable names (an input may share an output's name)
    and random term labels, duplicates included, keyed as the readers key them."""
    terms_of = {}

    def variables(vs):
        names = []
        for _ in vs:
            name = random_name(rng, breakers)
            while name in names:
                name += "'" if breakers and rng.random() < 0.1 else "~"
            names.append(name)
        out = []
        for v, name in zip(vs, names, strict=True):
            labels = [random_name(rng, breakers) for _ in v.terms]
            if len(labels) > 1 and rng.random() < 0.4:
                labels[-1] = labels[0]  # two terms with one label
            keys = unique_names(labels)
            terms = tuple(
                replace(t, name=k, label=label)
                for t, k, label in zip(v.terms, keys, labels, strict=True)
            )
            terms_of[id(v)] = dict(zip(v.term_names, keys, strict=True))
            out.append((v.name, replace(v, name=name, terms=terms)))
        return out

    ins, outs = variables(system.inputs), variables(system.outputs)
    in_map = {
        old: (new, terms_of[id(o)])
        for (old, new), o in zip(ins, system.inputs, strict=True)
    }
    out_map = {
        old: (new, terms_of[id(o)])
        for (old, new), o in zip(outs, system.outputs, strict=True)
    }
    rules = tuple(
        fj.Rule(
            tuple((in_map[v][0].name, in_map[v][1][t], n) for v, t, n in r.antecedent),
            tuple((out_map[v][0].name, out_map[v][1][t]) for v, t in r.consequent),
            r.connective,
            r.weight,
            complemented=r.complemented,
        )
        for r in system.rules
    )
    system = replace(
        system,
        inputs=tuple(v for _, v in ins),
        outputs=tuple(v for _, v in outs),
        rules=rules,
        name=random_name(rng, breakers),
    )
    return system, system.init_params()


def same(loaded, system, params):
    baked = bake(system, params, "test")
    assert loaded[0] == baked
    for a, b in zip(
        jax_leaves(loaded[1]), jax_leaves(baked.init_params()), strict=True
    ):
        np.testing.assert_array_equal(a, b)


def jax_leaves(tree):
    import jax

    return [np.asarray(x) for x in jax.tree_util.tree_leaves(tree)]


@pytest.mark.parametrize("seed", range(CASES))
def test_random_names_round_trip_through_fis_and_fll(seed):
    rng = np.random.default_rng(1000 + seed)
    kind = "sugeno" if seed % 4 == 0 else "mamdani"
    base, _ = random_system(rng, kind, shapes=MATLAB_SHAPES, complements=True)
    system, params = renamed(rng, base)
    same(fisio.loads(fisio.dumps(system, params)), system, params)
    base, _ = random_system(
        rng,
        kind,
        shapes=MATLAB_SHAPES + FUZZYLITE_ONLY_SHAPES,
        defaults=True,
        sugeno_operators=False,
        defuzzifiers=FLL_DEFUZZIFIERS,
    )
    system, params = renamed(rng, base)
    system = replace(  # some variables lock their range (.fll's lock-range)
        system,
        **{
            side: tuple(
                replace(v, lock_range=bool(rng.random() < 0.3))
                for v in getattr(system, side)
            )
            for side in ("inputs", "outputs")
        },
    )
    text = fllio.dumps(system, params)
    same(fllio.loads(text), system, params)
    if seed < 3:  # fuzzylite reads what was written: every name an identifier
        engine = fl.FllImporter().from_string(text)
        for v in (*engine.input_variables, *engine.output_variables):
            assert v.name.isidentifier() and v.name.isascii()
            assert all(t.name.isidentifier() for t in v.terms)
        assert len(engine.rule_blocks[0].rules) == system.n_rules


@pytest.mark.parametrize("seed", range(max(CASES // 4, 4)))
def test_names_a_fis_cannot_hold_are_refused_on_save(seed, tmp_path):
    """Line breaks in names: the save refuses naming the name, and writes nothing;
    every other random name loads back (a quote inside one doubled, as MATLAB reads
    it)."""
    rng = np.random.default_rng(5000 + seed)
    base, _ = random_system(rng)
    system, params = renamed(rng, base, breakers=True)
    path = tmp_path / "x.fis"
    try:
        fisio.save_fis(system, params, path)
    except ValueError as e:
        assert "cannot write .fis" in str(e) and "contains" in str(e)
        assert not path.exists()
        return
    same(fisio.load_fis(path), system, params)
    # .fll mangles every name, so it writes (unless MATLAB's som / lom differ from
    # fuzzylite's on an output range of both signs)
    try:
        fllio.save_fll(system, params, tmp_path / "x.fll")
    except ValueError as e:
        assert "both signs" in str(e) or "opposite signs" in str(e)
        return
    # (.fll holds fuzzylite's leftmost / rightmost maximum: MATLAB's som / lom on
    # a range of one sign, each output's own)
    methods = [
        maximum_as(system.defuzzifier, v.universe, "position") for v in system.outputs
    ]
    method = methods[0] if len(set(methods)) == 1 else tuple(methods)
    same(
        fllio.load_fll(tmp_path / "x.fll"), replace(system, defuzzifier=method), params
    )


def test_lone_surrogates_are_refused_on_save(tmp_path):
    system, params = fj.presets.paper_controller()
    bad = replace(system, name="\ud800")
    with pytest.raises(ValueError, match="lone surrogate"):
        fisio.save_fis(bad, params, tmp_path / "s.fis")
    assert not (tmp_path / "s.fis").exists()


def test_round_tripped_names_give_the_same_outputs():
    rng = np.random.default_rng(7)
    base, _ = random_system(rng, shapes=MATLAB_SHAPES)
    system, params = renamed(rng, base)
    x = np.random.default_rng(0).uniform(-10, 30, (64, len(system.inputs)))
    want = np.asarray(fj.evaluate(system, params, x))
    got = np.asarray(fj.evaluate(*fisio.loads(fisio.dumps(system, params)), x))
    np.testing.assert_array_equal(got, want)
