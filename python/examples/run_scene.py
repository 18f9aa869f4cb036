"""A scene run from Python as `swirl run` runs it: 46 soft disks at φ = 1, T_eff = 10⁻³, τ = 2,
with the mode-predicted and continuum G(q) beside the measured one. The scene is a dict of the
TOML file's tables; its files go to a temporary folder."""

import tempfile

from swirl import scene

tiny = {
    "name": "tiny",
    "seed": 3,
    "model": {"kind": "soft_disks", "box_side": 12.0, "packing_fraction": 1.0,
              "polydispersity": 0.3, "stiffness": 1.0},
    "dynamics": {"effective_temperature": 1e-3, "persistence_time": 2.0, "dt": 0.01,
                 "transient": 5.0, "duration": 60.0, "snapshot_interval": 0.5},
    "observables": {"velocity_structure": {"q_max": 2.0, "blocks": 4}},
    "predictions": {"modes": True, "continuum": True},
}
with tempfile.TemporaryDirectory() as out:
    r = scene.run(tiny, out=out)
    g = r["velocity_structure"]
    print(f"{r.raw['particles']} disks, {r.raw['snapshots']} snapshots; {g.x_label} against {g.y_label}")
    for k in range(len(g.x)):
        predicted = "  ".join(f"{label.split(' (')[0]} {v[k]:.3e}" for label, v in g.predictions.items())
        print(f"q = {g.x[k]:.3f}: G = {g.y[k]:.3e} ± {g.se[k]:.1e}   {predicted}")
