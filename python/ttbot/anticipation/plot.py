"""The figure of ``ttbot gp eval --plot PNG``: the anticipation paper's Fig. 7 (mean |X error|
against time before the opponent's hit, the GP beside the ridge reference and the middle pose's
flat line), with the calibration (95 % coverage) and, when measured, the sparse model's error
and query time against its budget B."""

from __future__ import annotations

from pathlib import Path

import numpy as np


def figure7(r: dict, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t = np.asarray(r["t_before_hit_s"])
    panels = 3 if "sparse_vs_exact" in r else 2
    fig, axes = plt.subplots(1, panels, figsize=(5.2 * panels, 4.2))
    ax = axes[0]
    ax.plot(t, r["x_error_cm"], "o-", ms=3, label="GP (PIC sparse)")
    ax.plot(t, r["ridge_x_error_cm"], "s--", ms=3, label="ridge reference")
    ax.plot(t, r["middle_pose_x_error_cm"], ":", color="grey", label="middle pose (X = 0)")
    ax.set_xlim(t.max(), t.min())
    ax.set_xlabel("time before the opponent's hit [s]")
    ax.set_ylabel("mean |X error| [cm]")
    ax.set_title("Fig. 7: target prediction error")
    ax.legend()
    ax.grid(alpha=0.3)

    ax = axes[1]
    ax.plot(t, r["coverage_95"], "o-", ms=3, label="X")
    ax.plot(t, r["coverage_95_z"], "s-", ms=3, label="Z")
    ax.axhspan(0.90, 0.98, color="green", alpha=0.1, label="goal 0.90-0.98")
    ax.axhline(0.95, color="grey", lw=0.8)
    ax.set_xlim(t.max(), t.min())
    ax.set_ylim(0.7, 1.0)
    ax.set_xlabel("time before the opponent's hit [s]")
    ax.set_ylabel("share inside the predicted 95 % interval")
    ax.set_title(f"calibration (NLPD {r['nlpd_overall']:.2f} vs ridge {r['ridge_nlpd_overall']:.2f})")
    ax.legend()
    ax.grid(alpha=0.3)

    if panels == 3:
        s = r["sparse_vs_exact"]
        B = [row["B"] for row in s["sweep"]]
        ax = axes[2]
        ax.loglog(B, [max(row["rms_vs_exact_cm"][0], 1e-4) for row in s["sweep"]], "o-", label="RMS(sparse - exact), X [cm]")
        ax.set_xlabel("budget B (inducing inputs)")
        ax.set_ylabel("RMS difference to the exact GP [cm]")
        ax2 = ax.twinx()
        ax2.loglog(B, [row["query_us"] for row in s["sweep"]], "s--", color="C1", label="query [us]")
        ax2.axhline(s["exact_query_us"], color="C1", ls=":", label="exact GP query [us]")
        ax2.set_ylabel("one query, both axes [us] (Python)")
        ax.set_title(f"sparse vs exact ({s['n_train']} samples)")
        h1, l1 = ax.get_legend_handles_labels()
        h2, l2 = ax2.get_legend_handles_labels()
        ax.legend(h1 + h2, l1 + l2, fontsize=8, loc="center left")
        ax.grid(alpha=0.3)
    fig.tight_layout()
    from ttbot.plots import save

    save(fig, path, dpi=110)
    plt.close(fig)
