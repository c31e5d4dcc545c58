"""Figures of :func:`.pipeline.identify` (measured against simulated), drawn by the
toolkit's :func:`workbench.plotting.plot_fit`."""

from __future__ import annotations

from .pipeline import PIPELINE, measured_signal


def plot_identification(res):
    """Figures of :func:`.pipeline.identify`: one per experiment."""
    from ....plotting import plot_fit

    outputs = PIPELINE[res.experiment.kind][3]
    unit = {"q1": ("$q_1$", "rad"), "q2": ("$q_2$", "rad"), "q4": ("$q_4$", "rad/s")}
    figs = {}
    for i, (e, pred) in enumerate([(res.experiment, res.prediction)]
                                  + [(v, p) for v, p, _ in res.validation]):
        role = "estimation" if i == 0 else "validation"
        figs[f"fit_{role}_{e.name}"] = lambda e=e, pred=pred: plot_fit(
            [(e.t, measured_signal(e, s), pred[:, k], *unit[s], f"{e.name}: {unit[s][0]}")
             for s, k in outputs.items()], "IPOPT output-error model",
            trim=10 if "q4" in outputs else 0)
    return figs


def identification_captions(res) -> dict[str, str]:
    """Captions of :func:`plot_identification`'s figures."""
    out = {}
    for i, e in enumerate([res.experiment] + [v for v, _, _ in res.validation]):
        role = "estimation" if i == 0 else "validation"
        out[f"fit_{role}_{e.name}"] = (
            f"The IPOPT output-error model on the {role} record {e.name} ({e.kind} "
            "experiment): measurement, simulated model and their difference.")
    return out
