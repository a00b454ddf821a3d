"""The figures of ``ttbot anticipation table --plot PNG``: the table's rows with their intervals,
the anticipation paper's Fig. 6 (each fixed pose on its own region and on the whole test set) and
Fig. 8 (success against the reaction time, the pose from the prediction and from the truth)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

ROW_LABELS = {"fixed": "fixed pose", "prediction": "prediction", "learned": "learned", "oracle": "oracle",
              "other_fixed": "other: fixed", "other_learned": "other: learned"}


def figures(r: dict, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 3, figsize=(16, 4.4))
    ax = axes[0]
    keys = list(r["rows"])
    vals = np.array([100 * r["rows"][k]["success"] for k in keys])
    lo = vals - np.array([100 * r["rows"][k]["ci95"][0] for k in keys])
    hi = np.array([100 * r["rows"][k]["ci95"][1] for k in keys]) - vals
    ax.bar(range(len(keys)), vals, yerr=[lo, hi], capsize=4, color=["C0", "C1", "C2", "C3", "C0", "C2"][:len(keys)])
    ax.set_xticks(range(len(keys)), [ROW_LABELS[k] for k in keys], rotation=20)
    ax.set_ylabel("success [%] (95 % bootstrap over rallies)")
    ax.set_ylim(0, 100)
    ax.set_title("reaction policies (test set; other players)")

    ax = axes[1]
    poses = [k for k in ("forehand", "middle", "backhand") if k in r["fig6"]]
    own = [100 * (r["fig6"][p]["own_region"] or 0) for p in poses]
    whole = [100 * r["fig6"][p]["all"] for p in poses]
    x = np.arange(len(poses))
    ax.bar(x - 0.2, own, 0.4, label="on its own region")
    ax.bar(x + 0.2, whole, 0.4, label="on the whole test set")
    ax.set_xticks(x, poses)
    ax.set_ylim(0, 100)
    ax.set_ylabel("success [%]")
    ax.set_title(f"Fig. 6: fixed poses (moved at tau = {r['fig6']['tau_s']:+.3f} s)")
    ax.legend(loc="lower right")

    ax = axes[2]
    f8 = r["fig8"]
    t = np.asarray(f8["tau_s"])
    ax.plot(t, 100 * np.asarray(f8["prediction"]), "o-", ms=3, label="pose from the prediction")
    ax.plot(t, 100 * np.asarray(f8["truth"]), "s--", ms=3, label="pose of the true hitting point")
    ax.axhline(100 * r["rows"]["learned"]["success"], color="C2", ls=":", label="learned policy")
    ax.set_xlabel("reaction time relative to the opponent's contact [s]")
    ax.set_ylabel("success [%]")
    ax.set_ylim(0, 100)
    ax.set_title("Fig. 8: success against reaction time (test set)")
    ax.legend(loc="lower left")
    fig.tight_layout()
    from ttbot.plots import save

    save(fig, path, dpi=110)
    plt.close(fig)
