"""The values seed 000 reports for its five skills (section VI.A-B, Table 2, Fig. 9), as constants.

The extracted text is garbled where arrows and table cells were lost; this is how it was read:

- HMM sequences (VI.A): the five sequences run together after the grasp one, e.g. ``... → 4 → 41 →
  3 → ...``. A merged token is split where one skill ends and the next begins (``41`` = alignment's
  last 4, handover's first 1; ``31`` = handover's last 3, insert1's first 1; ``115 → 5`` = insert1's
  last 1, then insert2's 11 → 5, one 5 read as doubled), so that each sequence has the length of the
  GMR / LWR sequences of the same skill, within one step.
- LWR / GMR sequences (VI.B) are listed in the skill order of the GMR component counts
  (35, 13, 20, 7, 10), i.e. grasp, handover, alignment, insert1, insert2 (workbench.config.SKILLS).
- Table 2 (B of the grasp HMM): cells wrapped onto a second line are joined (``0.7`` / ``99`` =
  0.799, ``0.0`` / ``98`` = 0.098); every row then sums to 1 within 0.006.
- A of the grasp HMM (VI.A): ``00`` in row 6 is a lost cell separator (0, 0); row 5 reads
  0.241, 0.789, which sums to 1.03: kept as printed.
- Fig. 9 has no numbers in the text; only the statement below is reported, nothing is invented.
"""

from __future__ import annotations

# generated sequences: method -> skill -> motion numbers (Table 1)
GENERATED: dict[str, dict[str, tuple[int, ...]]] = {
    "hmm": {
        "grasp": (12, 5, 2, 2, 3, 1, 5, 1, 1, 1, 5),
        "handover": (1, 3, 7, 5, 1, 1, 3, 2, 3, 3),
        "alignment": (4, 4, 8, 9, 8, 8, 9, 10, 9, 10, 4, 4),
        "insert1": (1, 5, 1, 1, 1),
        "insert2": (11, 5, 7, 3, 3, 3),
    },
    "lwr": {
        "grasp": (2, 3, 3, 3, 2, 2, 3, 3, 2, 2),
        "handover": (1, 3, 5, 5, 3, 1, 2, 2, 3, 3),
        "alignment": (4, 5, 6, 6, 7, 8, 9, 10, 10, 9, 8, 6, 4),
        "insert1": (2, 3, 2, 1, 1),
        "insert2": (11, 4, 5, 4, 4, 3),
    },
    "gmr": {
        "grasp": (10, 4, 3, 4, 3, 3, 3, 2, 4, 1, 2),
        "handover": (1, 3, 7, 5, 2, 1, 1, 2, 3, 3),
        "alignment": (4, 4, 8, 8, 9, 8, 8, 9, 10, 9, 10, 4, 4),
        "insert1": (1, 5, 1, 1, 1),
        "insert2": (11, 5, 7, 4, 3, 4),
    },
}

# Gaussian components of the GMR baseline per skill (VI.B)
GMR_COMPONENTS = {"grasp": 35, "handover": 13, "alignment": 20, "insert1": 7, "insert2": 10}

# Fig. 9: the text's only statement about the BLEU ("precision score") of the three methods
BLEU_STATEMENT = {"hmm": "close to 0.9", "gmr": "much lower than 0.9", "lwr": "much lower than 0.9"}
FIG9 = "Fig. 9 (no numbers in the text): HMM's precision score is close to 0.9; GMR's and LWR's are much lower."

# Table 2: emission matrix B of the grasp HMM, 11 states x the symbols below (motion numbers)
GRASP_B_SYMBOLS = (1, 2, 3, 5, 6, 7, 8, 12)
GRASP_B = (
    (0.0, 0.1, 0.0, 0.0, 0.101, 0.0, 0.0, 0.799),
    (0.0, 0.299, 0.0, 0.505, 0.098, 0.098, 0.0, 0.0),
    (0.146, 0.585, 0.0, 0.269, 0.0, 0.0, 0.0, 0.0),
    (0.2, 0.569, 0.228, 0.002, 0.0, 0.0, 0.0, 0.0),
    (0.032, 0.26, 0.708, 0.0, 0.0, 0.0, 0.0, 0.0),
    (0.548, 0.269, 0.133, 0.05, 0.0, 0.0, 0.0, 0.0),
    (0.001, 0.0, 0.107, 0.886, 0.0, 0.0, 0.0, 0.0),
    (0.932, 0.0, 0.017, 0.051, 0.0, 0.0, 0.0, 0.0),
    (0.803, 0.0, 0.0, 0.197, 0.0, 0.0, 0.0, 0.0),
    (0.612, 0.0, 0.0, 0.005, 0.0, 0.383, 0.0, 0.0),
    (0.065, 0.0, 0.0, 0.935, 0.0, 0.0, 0.0, 0.0),
)

# transition matrix A of the grasp HMM (VI.A): a band i -> i, i + 1; row i as (a_ii, a_i,i+1)
_GRASP_A_BAND = ((0.002, 0.998), (0.021, 0.979), (0.441, 0.559), (0.255, 0.745), (0.241, 0.789),
                 (0.259, 0.741), (0.035, 0.965), (0.355, 0.645), (0.145, 0.855), (0.016, 0.984), (1.0,))
GRASP_A = tuple(tuple(row[j - i] if 0 <= j - i < len(row) else 0.0 for j in range(11))
                for i, row in enumerate(_GRASP_A_BAND))

# π before training (VI.A)
GRASP_START = (0.4, 0.2, 0.2, 0.2, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
