"""Literature values every model is checked against (one copy, with provenance).

Used by the tests of each model, the comparisons harness and the benchmarks.
"""

#: Hodges & Rutkowski (1981) / Wright et al. (1982), six decimals as printed
#: (as printed in both papers): uniform rotating cantilever, zero hub radius; speed
#: lambda = W sqrt(mu l^4/EI) -> (flap 1, flap 2, flap 3, in-plane 1), in units of
#: sqrt(EI/(mu l^4)).
ROTATING_CANTILEVER_TABLE = {
    0: (3.516015, 22.034492, 61.697214, 3.516015),
    1: (3.681647, 22.181011, 61.841763, 3.543236),
    2: (4.137320, 22.614922, 62.273184, 3.621797),
    4: (5.585001, 24.273349, 63.966760, 3.897723),
    6: (7.360373, 26.809082, 66.683914, 4.263225),
    8: (9.256838, 29.995382, 70.292962, 4.657150),
    10: (11.202328, 33.640366, 74.649295, 5.048975),
    12: (13.170150, 37.603112, 79.614478, 5.427049),
}
ROTATING_CANTILEVER_PROVENANCE = (
    "Hodges & Rutkowski, AIAA J. 19 (1981) 1459; Wright, Smith, Thresher & Wang, J. Appl. Mech. 49 "
    "(1982) 197: uniform rotating cantilever, zero hub radius, six printed decimals")
#: Half a unit of the last printed decimal, in table units.
ROTATING_CANTILEVER_HALF_DIGIT = 5e-7
