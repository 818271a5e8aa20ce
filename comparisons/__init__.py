"""The bridge: scenarios, solver adapters, metrics, verdicts, campaigns, reports and the CLI.

The domain modules sit at the top (`scenario`, `frames`, `metrics`, `verdict`, `generators`,
`edge_cases`, `solvers`); the machinery and the outputs are packages built on them:
`campaign` (spec -> scenarios -> chunks -> rows -> summary), `timeline`, `report`, and
`commands` with `cli`, the `xcheck` command.

Examples
--------
A scenario from TOML: the thrust axis +Z_B aligned with +X_N first, then maximum power of
arrays turning about +Y_B with the Sun along +Y_N (perpendicular to the thrust direction):

>>> from comparisons import scenario, verdict
>>> from comparisons.solvers import registry
>>> sc = scenario.loads_toml('''
... name = "example"
... [attitude]
... sigma_BN = [0.0, 0.0, 0.0]
... [[requirements]]
... kind = "align"
... body_B = [0.0, 0.0, 1.0]
... inertial_N = [1.0, 0.0, 0.0]
... [[requirements]]
... kind = "power"
... body_B = [0.0, 1.0, 0.0]
... inertial_N = [0.0, 1.0, 0.0]
... K = 0.0
... ''')
>>> sc.order
('align', 'power')

The analytic solver by name (`registry.names()` lists the built-ins). The reference keeps
the alignment exactly, and since the Sun is perpendicular to the thrust direction it can be
put perpendicular to the drive axis: zero incidence.

>>> registry.names()
['analytic', 'oracle', 'sampling', 'basilisk']
>>> (solution,) = registry.get("analytic").solve([sc])
>>> solution.status
'ok'
>>> [round(float(x), 12) + 0.0 for x in solution.RN @ [1.0, 0.0, 0.0]]
[0.0, 0.0, 1.0]
>>> round(verdict.solution_metrics(sc, solution)["incidence_rad"], 12)
0.0
"""
