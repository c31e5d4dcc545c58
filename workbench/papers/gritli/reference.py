"""Numbers printed in Gritli et al. 2017 and in the checked errata (see docs/papers.md).

Paper data, kept out of the compute modules: the problem scripts compare with these
values (as *paper* checks) or show them beside the workbench's own results; no
computation uses them as targets.
"""

#: Table 2 of Gritli 2017 as printed.  The text is garbled (errata): the eps = 0.01 row
#: holds two vectors and a row reads "0.000"; the reading below assigns them in order
#: (0.01 -> first vector, 0.005 -> second, "0.000" -> 0.001).  K is not unique (feasp
#: minimises a margin), so these digits are shown beside ours, not used as targets.
PAPER_TABLE2 = {
    0.1: [48.5437, 66.7622, 20.9706],
    0.05: [304.4274, 603.7444, 298.4429],
    0.01: [239.0992, 500.4151, 196.2109],
    0.005: [343.4758, 786.0560, 290.5334],
    0.001: [4768.16, 10418.68, 4837.79],
    0.0005: [3230.59, 7633.10, 2909.52],
}

#: The period of the reference cycle at k4 = 27.201 as the errata round it (s); "after
#: four periods" in the errata's statements about the tracking error means t >= 4 T.
REFERENCE_PERIOD_S = 0.59
