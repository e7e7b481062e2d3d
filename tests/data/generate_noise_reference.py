#!/usr/bin/python3
"""Independent reference draws of a trial's noise (SPEC §15), written from the
published Philox4x32-10 (Salmon, Moraes, Dror, Shaw: "Parallel random numbers:
as easy as 1, 2, 3", SC 2011) and the address layout and conversions that
SPEC §15 and core/random.hpp document, without any of uavgeo's code.

Layout of one draw's Philox call:
  key     = (seed mod 2^32, seed >> 32)
  counter = (trial, 0x75617667 ("uavg"), phase << 20 | waypoint_in_phase,
             uav << 13 | repeat << 3 | purpose)
  purpose = index of the sensor kind (aoa 0, scan 1, tdoa 2, fdoa 3) for a
            measurement; 4 + that index for the kind's per-repeat draw (at
            uav 0)
  output words w0..w3 -> a = w0 << 32 | w1, b = w2 << 32 | w3
  uniform(x) = (x >> 11) * 2^-53                 in [0, 1)
  normal     = sqrt(-2 log(1 - uniform(a))) * cos(2 pi uniform(b))
  per-repeat uniform = uniform(a)

The script checks its Philox against Random123's known-answer vectors and
writes tests/data/noise_reference.json; rerun with
/usr/bin/python3 tests/data/generate_noise_reference.py (fixed cases, so the
file is rewritten byte for byte).
"""
import json
import math
import os

MASK = 0xFFFFFFFF
KINDS = ["aoa", "scan", "tdoa", "fdoa"]


def philox4x32_10(counter, key):
    c = list(counter)
    k = list(key)
    for r in range(10):
        if r > 0:
            k = [(k[0] + 0x9E3779B9) & MASK, (k[1] + 0xBB67AE85) & MASK]
        p0 = 0xD2511F53 * c[0]
        p1 = 0xCD9E8D57 * c[2]
        hi0, lo0 = p0 >> 32, p0 & MASK
        hi1, lo1 = p1 >> 32, p1 & MASK
        c = [hi1 ^ c[1] ^ k[0], lo1, hi0 ^ c[3] ^ k[1], lo0]
    return c


KNOWN_ANSWERS = [
    ((0, 0, 0, 0), (0, 0), (0x6627E8D5, 0xE169C58D, 0xBC57AC4C, 0x9B00DBD8)),
    ((MASK, MASK, MASK, MASK), (MASK, MASK), (0x408F276D, 0x41C83B0E, 0xA20BC7C6, 0x6D5451FD)),
    ((0x243F6A88, 0x85A308D3, 0x13198A2E, 0x03707344), (0xA4093822, 0x299F31D0),
     (0xD16CFE09, 0x94FDCCEB, 0x5001E420, 0x24126EA1)),
]
for counter, key, expected in KNOWN_ANSWERS:
    assert tuple(philox4x32_10(counter, key)) == expected


def words(seed, trial, phase, waypoint, uav, repeat, purpose):
    counter = (trial, 0x75617667, phase << 20 | waypoint, uav << 13 | repeat << 3 | purpose)
    w = philox4x32_10(counter, (seed & MASK, seed >> 32))
    return w[0] << 32 | w[1], w[2] << 32 | w[3]


def uniform(x):
    return (x >> 11) * 2.0 ** -53


def case(seed, trial, phase, waypoint, uav, kind, repeat):
    a, b = words(seed, trial, phase, waypoint, uav, repeat, KINDS.index(kind))
    normal = math.sqrt(-2.0 * math.log(1.0 - uniform(a))) * math.cos(2.0 * math.pi * uniform(b))
    per_repeat, _ = words(seed, trial, phase, waypoint, 0, repeat, 4 + KINDS.index(kind))
    return {"seed": seed, "trial": trial, "phase": phase, "waypoint": waypoint, "uav": uav, "kind": kind,
            "repeat": repeat, "normal": normal, "repeat_uniform": uniform(per_repeat)}


CASES = [
    (0, 0, 0, 0, 0, "aoa", 0),
    (1, 0, 0, 0, 0, "aoa", 0),
    (1, 0, 0, 1, 0, "aoa", 0),
    (1, 1, 0, 0, 0, "aoa", 0),
    (1, 0, 1, 0, 0, "aoa", 0),
    (1, 0, 0, 0, 1, "aoa", 0),
    (1, 0, 0, 0, 0, "scan", 0),
    (1, 0, 0, 0, 0, "tdoa", 0),
    (1, 0, 0, 0, 0, "fdoa", 0),
    (1, 0, 0, 0, 0, "aoa", 1),
    (20261215, 7, 1, 249, 2, "scan", 0),
    (20261215, 99999999, 999, 999999, 999, "fdoa", 999),
    (2**64 - 1, 2**32 - 1, 3, 123456, 17, "tdoa", 42),
    (0x0123456789ABCDEF, 123, 2, 77, 5, "aoa", 3),
    (0x0123456789ABCDEF, 123, 2, 77, 5, "scan", 3),
    (0x0123456789ABCDEF, 123, 2, 77, 5, "tdoa", 3),
    (0x0123456789ABCDEF, 123, 2, 77, 5, "fdoa", 3),
    (5, 17, 0, 0, 2, "aoa", 1),
    (5, 17, 6, 7142, 2, "aoa", 1),
    (42, 3, 1, 7, 0, "aoa", 0),
    (42, 3, 1, 7, 1, "scan", 0),
    (42, 3, 1, 7, 2, "scan", 0),
]

if __name__ == "__main__":
    out = [case(*c) for c in CASES]
    path = os.path.join(os.path.dirname(os.path.abspath(__file__)), "noise_reference.json")
    with open(path, "w") as f:
        json.dump(out, f, indent=1)
        f.write("\n")
