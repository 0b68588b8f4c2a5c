"""The seed paper's own numbers (Tables IV, V and VI), for printing beside ours.

These are the paper's figures, copied as published; nothing in the project computes
from them. Rows are keyed by our controller names, columns by path.
"""

from __future__ import annotations

PATHS = ("straight", "circular", "triangular", "lissajous")

# Table IV: controller efforts, (max |wR| [rad/s], max |wL| [rad/s], integral [rad]).
TABLE_IV = {
    "jacobian_transpose": {
        "straight": (42.4, 48.2, 74.5),
        "circular": (42.4, 48.2, 196.9),
        "triangular": (43.2, 48.2, 129.4),
        "lissajous": (42.4, 48.2, 429.4),
    },
    "clik": {
        "straight": (2.9, 2.8, 57.17),
        "circular": (3.5, 2.8, 177.3),
        "triangular": (53.2, 59.0, 111.3),
        "lissajous": (3.1, 3.3, 412.0),
    },
    "flc_published": {
        "straight": (3.2, 3.2, 55.66),
        "circular": (3.5, 2.8, 177.3),
        "triangular": (8.9, 4.6, 101.9),
        "lissajous": (3.1, 3.2, 411.0),
    },
}

# Table V: tracking, (RMS e_xy, max e_xy, std e_xy) [m].
TABLE_V = {
    "mns": {
        "straight": (0.2988, 0.1870, 0.0560),
        "circular": (0.3716, 0.02168, 0.0664),
        "triangular": (0.2691, 0.1384, 0.0391),
        "lissajous": (0.5061, 0.4831, 0.1387),
    },
    "jacobian_transpose": {
        "straight": (0.1188, 0.0233, 0.0010),
        "circular": (0.1185, 0.0232, 0.0005),
        "triangular": (0.1190, 0.0233, 0.0013),
        "lissajous": (0.1184, 0.0233, 0.0004),
    },
    "clik": {
        "straight": (0.0289, 0.0141, 0.0024),
        "circular": (0.0785, 0.0141, 0.0006),
        "triangular": (0.0475, 0.0141, 0.0035),
        "lissajous": (0.0813, 0.0141, 0.0005),
    },
    "flc_default": {
        "straight": (0.0182, 0.0479, 0.0076),
        "circular": (0.0172, 0.0604, 0.0085),
        "triangular": (0.0199, 0.0748, 0.0128),
        "lissajous": (0.0168, 0.0597, 0.0058),
    },
    "flc_published": {
        "straight": (0.0168, 0.0401, 0.0065),
        "circular": (0.0149, 0.0508, 0.0073),
        "triangular": (0.0163, 0.0518, 0.0093),
        "lissajous": (0.0146, 0.0393, 0.0045),
    },
}

# Table VI: with and without noise, (RMS, max, std) [m]. "Normal FLC" is the
# un-optimised FLC; "FLC with noise" the optimised FLC under localisation noise.
TABLE_VI = {
    "flc_default": {
        "straight": (0.0182, 0.0679, 0.0078),
        "circular": (0.0172, 0.0604, 0.0065),
        "triangular": (0.0178, 0.0546, 0.0103),
        "lissajous": (0.0168, 0.0499, 0.0058),
    },
    "fuzzy_smc": {
        "straight": (0.0173, 0.0515, 0.0067),
        "circular": (0.0162, 0.0521, 0.0061),
        "triangular": (0.0169, 0.0597, 0.0105),
        "lissajous": (0.0159, 0.0710, 0.0109),
    },
    "type3_flc": {
        "straight": (0.0169, 0.0507, 0.0064),
        "circular": (0.01537, 0.0513, 0.0057),
        "triangular": (0.0178, 0.538, 0.0204),
        "lissajous": (0.0153, 0.0399, 0.0049),
    },
    "flc_published_noise": {
        "straight": (0.0188, 0.0864, 0.0124),
        "circular": (0.0178, 0.0748, 0.0125),
        "triangular": (0.0213, 0.1196, 0.0212),
        "lissajous": (0.0174, 0.0710, 0.0109),
    },
    "flc_published": TABLE_V["flc_published"],
}
