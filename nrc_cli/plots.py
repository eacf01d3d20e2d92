"""Figures of a run, drawn with matplotlib's object API (no pyplot, no global state, no screen).

Which figures a run gets its method declares (``Method.figures``, names of the functions
below); each is drawn when the run recorded what it needs (a figure of an empty learning curve
is not drawn). The reach figure draws the real arm as it stood (wear included) from the
``arms`` array the method saved.
"""

from __future__ import annotations

import math

import numpy as np
from matplotlib.collections import LineCollection
from matplotlib.figure import Figure

from nrc_cli.methods import METHODS
from nrc_cli.results import Claim, RunResult


def figures(result: RunResult) -> dict[str, Figure]:
    """The figures the run's method declares, of those it has the data for."""
    a = result.arrays
    drawable = {
        "reach": (reach_figure, "targets" in a and "reached" in a),
        "learning_curve": (curve_figure, bool(result.history) and len(next(iter(result.history.values()))) > 1),
        "lattice": (lattice_figure, "lattice_hand" in a),
        "joint_patterns": (joint_patterns_figure, len(a.get("record_t_qd_q", ())) > 0),
        "rooms": (rooms_figure, "rooms" in a and "recalled" in a),
        "road": (road_figure, "road_xy" in a or "retina_strip" in a),
        "hysteresis": (hysteresis_figure, "hysteresis_loop" in a),
        "muscle_tracking": (muscle_tracking_figure, "muscle_last_phi" in a),
    }
    declared = METHODS.get(result.spec.method.kind).figures
    return {name: drawable[name][0](result) for name in declared if drawable[name][1]}


def animations(result: RunResult) -> dict[str, object]:
    """The animations of a run (name -> a function writing it to a path): one short drive of a
    road-following controller, when the run kept its frames."""
    if len(result.arrays.get("gif_pose", ())) > 1:
        return {"drive": lambda path: drive_animation(result, path)}
    return {}


def muscle_tracking_figure(result: RunResult) -> Figure:
    """One rubber-muscle joint following its swing: the desired and the actual angle in the
    first period of learning and the last (the first is the PD loop alone's: nothing is learned
    yet); below, the last period's command split into its feed-forward (learned) and feedback
    parts."""
    a = result.arrays
    t, d = a["muscle_t"], np.degrees(a["muscle_phi_d"])
    fig = Figure(figsize=(8, 6.5), layout="constrained")
    top, bottom = fig.subplots(2, 1, sharex=True)
    top.plot(t, d, color="0.5", lw=2.5, label="desired phi_d")
    top.plot(t, np.degrees(a["muscle_first_phi"]), color="tab:orange", lw=1.0, label="first period")
    top.plot(t, np.degrees(a["muscle_last_phi"]), color="tab:red", lw=1.0, label="last period")
    top.set_ylabel("joint angle phi (degrees from neutral)")
    top.grid(alpha=0.3)
    top.legend(fontsize=7)
    bottom.plot(t, a["muscle_last_ff"], color="tab:green", label="feed-forward dP_i (learned)")
    bottom.plot(t, a["muscle_last_fb"], color="tab:purple", label="feedback dP_f")
    bottom.set_ylabel("command (bar)")
    bottom.set_xlabel("time within the period (s)")
    bottom.grid(alpha=0.3)
    bottom.legend(fontsize=7)
    fig.suptitle(_title(result), fontsize=9)
    return fig


def hysteresis_figure(result: RunResult) -> Figure:
    """The rubber-muscle arm's hysteresis loop: the elbow's angle against its pair's pressure
    difference, swept up and then down (the others at 0), as the plant's friction makes it."""
    rows = result.arrays["hysteresis_loop"]
    fig = Figure(figsize=(5.5, 4.2), layout="constrained")
    ax = fig.subplots()
    ax.plot(rows[:, 0], rows[:, 1], color="tab:blue", label="dP going up")
    ax.plot(rows[:, 0], rows[:, 2], color="tab:red", label="dP coming down")
    width = float(np.max(np.abs(rows[:, 1] - rows[:, 2])))
    ax.set_xlabel("elbow pressure difference dP (bar)")
    ax.set_ylabel("elbow angle theta_3 (degrees)")
    ax.set_title(f"loop width {width:.2f} degrees", fontsize=9)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.suptitle(_title(result), fontsize=9)
    return fig


def road_figure(result: RunResult) -> Figure:
    """The first held-out road from above with the path driven and the interventions marked
    (red), the trees beside it; a closer look at 150 m of it (around the first intervention, or
    near the start); under them a strip of the camera retinas of test views."""
    a = result.arrays
    fig = Figure(figsize=(11, 8), layout="constrained")
    top, middle, bottom = fig.subfigures(3, 1, height_ratios=[1.4, 2.2, 1.3])
    if "road_xy" in a:
        xy, half = a["road_xy"], a["road_width"] / 2
        d = np.gradient(xy, axis=0)
        n = np.stack([-d[:, 1], d[:, 0]], axis=1) / np.maximum(np.linalg.norm(d, axis=1, keepdims=True), 1e-12)
        path, marks, trees = a["driven_path"], a["interventions_xy"], a["trees"]
        centre = marks[0] if len(marks) else (path[min(len(path) - 1, 75)] if len(path) else xy[0])
        for part, zoom in ((top, None), (middle, centre)):
            ax = part.subplots()
            for side in (-1, 1):
                edge = xy + side * half[:, None] * n
                ax.plot(edge[:, 0], edge[:, 1], color="0.45", lw=0.6)
            if len(trees):
                ax.plot(trees[:, 0], trees[:, 1], ".", color="tab:green", ms=2 if zoom is None else 6, label="trees")
            if len(path):
                ax.plot(path[:, 0], path[:, 1], color="tab:blue", lw=0.8, label="driven (the car's centre)")
            if len(marks):
                ax.plot(
                    marks[:, 0], marks[:, 1], "x", color="tab:red", ms=7, mew=2, label=f"interventions ({len(marks)})"
                )
            ax.set_aspect("equal", adjustable="box" if zoom is not None else "datalim")
            if zoom is not None:
                ax.set_xlim(zoom[0] - 75, zoom[0] + 75)
                ax.set_ylim(zoom[1] - 20, zoom[1] + 20)
                ax.set_title("150 m of it" + (", around the first intervention" if len(marks) else ""), fontsize=9)
                ax.legend(loc="upper right", fontsize=7)
            else:
                ax.set_title("the first held-out road", fontsize=9)
            ax.set_xlabel("x (m)", fontsize=8)
            ax.set_ylabel("y (m)", fontsize=8)
    if "retina_strip" in a:
        strip = a["retina_strip"]
        axes = np.atleast_1d(bottom.subplots(1, len(strip)))
        pairs = a.get("test_kappa_pred")
        for k, (ax, img) in enumerate(zip(axes, strip, strict=True)):
            ax.imshow(img, cmap="gray", vmin=0, vmax=1)
            ax.set_xticks([])
            ax.set_yticks([])
            if pairs is not None:
                ax.set_title(f"teacher {pairs[k, 0]:+.3f}\nsteers {pairs[k, 1]:+.3f}", fontsize=7)
        bottom.suptitle("camera retinas of held-out views, curvatures in 1/m", fontsize=8)
    fig.suptitle(_title(result), fontsize=10)
    return fig


def drive_animation(result: RunResult, path, fps: int = 10) -> None:
    """An animated GIF of the first frames of the first drive: the car on the road from above,
    its camera and laser retinas, and the output hill (the command at its peak)."""
    from matplotlib.animation import FuncAnimation, PillowWriter

    a = result.arrays
    cams, lasers, outs, poses = a["gif_camera"], a["gif_laser"], a["gif_output"], a["gif_pose"]
    fig = Figure(figsize=(9, 2.6))  # a fixed layout: a constrained one is solved anew every frame
    fig.subplots_adjust(left=0.02, right=0.98, bottom=0.1, top=0.88, wspace=0.25)
    ax_map, ax_cam, ax_las, ax_out = fig.subplots(1, 4, gridspec_kw={"width_ratios": [1.2, 1, 1, 1.3]})
    lo, hi = poses[:, :2].min(axis=0) - 25, poses[:, :2].max(axis=0) + 25  # only what the frames show
    xy, trees = a["road_xy"], a["trees"]
    xy = xy[np.all((xy >= lo) & (xy <= hi), axis=1)]
    trees = trees[np.all((trees >= lo) & (trees <= hi), axis=1)] if len(trees) else trees
    ax_map.plot(xy[:, 0], xy[:, 1], color="0.6", lw=4)
    ax_map.set_xticks([])
    ax_map.set_yticks([])
    if len(trees):
        ax_map.plot(trees[:, 0], trees[:, 1], ".", color="tab:green", ms=3)
    (car,) = ax_map.plot([], [], color="tab:blue", lw=3)
    ax_map.set_aspect("equal")
    ax_map.set_title("from above (40 m)", fontsize=8)
    cam = ax_cam.imshow(cams[0], cmap="gray", vmin=0, vmax=1)
    ax_cam.set_title("camera", fontsize=8)
    las = ax_las.imshow(lasers[0], cmap="gray", vmin=0, vmax=1, aspect="auto")
    ax_las.set_title("laser", fontsize=8)
    for ax in (ax_cam, ax_las):
        ax.set_xticks([])
        ax.set_yticks([])
    has_out = outs.ndim == 2 and outs.shape[1] > 0
    (hill,) = ax_out.plot(np.arange(outs.shape[1]) if has_out else [], outs[0] if has_out else [], color="tab:orange")
    ax_out.set_ylim(-1.1, 1.1)
    ax_out.set_title("output units (left .. right)" if has_out else "no output units", fontsize=8)

    def frame(k: int):
        x, y, h = poses[k]
        c, s = np.cos(h), np.sin(h)
        car.set_data([x - 2.25 * c, x + 2.25 * c], [y - 2.25 * s, y + 2.25 * s])
        ax_map.set_xlim(x - 20, x + 20)
        ax_map.set_ylim(y - 20, y + 20)
        cam.set_data(cams[k])
        las.set_data(lasers[k])
        if has_out:
            hill.set_ydata(outs[k])
        return car, cam, las, hill

    FuncAnimation(fig, frame, frames=len(poses), blit=False).save(str(path), writer=PillowWriter(fps=fps), dpi=70)


def rooms_figure(result: RunResult) -> Figure:
    """Figure 8.8 of the book, as a run saw it: the stored maps of the rooms, one trial's door
    scan (grey: unknown), the map recalled from it, and the planned path on the true room
    (red if it failed)."""
    a = result.arrays
    stored, rooms = a["stored"], a["rooms"]
    room, goal = int(a["trial"][0]), a["trial"][1:]
    k = min(len(stored), 6)
    fig = Figure(figsize=(2.2 * (k + 3), 2.8), layout="constrained")
    axes = fig.subplots(1, k + 3, squeeze=False)[0]

    def show(ax, grid, title):
        ax.imshow(np.where(grid > 0, 0.0, np.where(grid < 0, 1.0, 0.6)), cmap="gray", vmin=0, vmax=1)
        ax.set_title(title, fontsize=8)
        ax.set_xticks([])
        ax.set_yticks([])

    for i in range(k):
        show(axes[i], stored[i], f"stored room {i}" + (" (entered)" if i == room else ""))
    show(axes[k], a["scan"], "door scan")
    show(axes[k + 1], a["recalled"], "recalled")
    show(axes[k + 2], np.where(rooms[room] > 0, 1, -1), "path on the true room")
    path = a["path"]
    reached = len(path) > 1 and tuple(path[-1]) == tuple(goal)
    axes[k + 2].plot(path[:, 1], path[:, 0], color="tab:blue" if reached else "tab:red", lw=1.5)
    axes[k + 2].plot([goal[1]], [goal[0]], "*", color="tab:orange", ms=9)
    fig.suptitle(_title(result), fontsize=9)
    return fig


def joint_patterns_figure(result: RunResult, seconds: float = 10.0) -> Figure:
    """Figure 8.7 of the book, before and after: the desired and the actual pattern of each joint
    over the first and the last ``seconds`` of learning, and the tracking errors (they are mrad,
    invisible on the patterns' scale)."""
    rec = result.arrays["record_t_qd_q"]
    t = rec[:, 0]
    spans = [t < t[0] + seconds, t > t[-1] - seconds]
    fig = Figure(figsize=(11, 9), layout="constrained")
    axes = fig.subplots(4, 2, sharex="col", squeeze=False)
    for col, (span, when) in enumerate(zip(spans, ("first", "last"), strict=True)):
        for k in range(3):
            ax = axes[k, col]
            ax.plot(t[span], rec[span, 1 + k], color="0.5", lw=2.5, label="desired theta_d")
            ax.plot(t[span], rec[span, 4 + k], color="tab:red", lw=1.0, label="actual theta")
            ax.set_ylabel(f"theta_{k + 1} (rad)")
            ax.grid(alpha=0.3)
            if k == 0:
                ax.set_title(f"the {when} {seconds:g} s")
            axes[3, col].plot(t[span], 1000 * (rec[span, 1 + k] - rec[span, 4 + k]), lw=1.0, label=f"joint {k + 1}")
        axes[3, col].set_ylabel("theta_d - theta (mrad)")
        axes[3, col].grid(alpha=0.3)
        axes[3, col].set_xlabel("simulated time (s)")
    axes[3, 0].legend(loc="upper right", fontsize=7)
    axes[0, 0].legend(loc="upper right", fontsize=7)
    fig.suptitle(_title(result), fontsize=10)
    return fig


def lattice_figure(result: RunResult) -> Figure:
    """The map in the workspace (the picture of Ritter et al.'s paper): each neuron drawn where
    its posture theta_k puts the hand, lattice neighbours joined; from above and from the side."""
    pts, edges = result.arrays["lattice_hand"], result.arrays["lattice_edges"].astype(int)
    fig = Figure(figsize=(11, 5), layout="constrained")
    for ax, (i, j, xl, yl) in zip(
        fig.subplots(1, 2), [(0, 1, "x (m)", "y (m)"), (0, 2, "x (m)", "z (m)")], strict=True
    ):
        if "targets" in result.arrays:
            t = result.arrays["targets"][:1000]
            ax.scatter(t[:, i], t[:, j], s=2, color="0.8", label="targets")
        ax.add_collection(LineCollection(pts[edges][:, :, [i, j]], colors="tab:blue", linewidths=0.6))
        ax.scatter(pts[:, i], pts[:, j], s=6, color="tab:blue", label="neurons at fk(theta_k)")
        ax.set_xlabel(xl)
        ax.set_ylabel(yl)
        ax.set_aspect("equal", adjustable="datalim")
        ax.legend(loc="upper right", fontsize=7)
    fig.suptitle(_title(result), fontsize=10)
    return fig


def _title(result: RunResult) -> str:
    s = result.spec
    return f"{s.name}: {s.method.kind} on {s.plant.kind} (seed {s.seed})"


def reach_figure(result: RunResult, max_points: int = 400) -> Figure:
    """Targets (circles) against where the hand went (crosses), joined by the error, coloured by
    its size; unsolved targets in red. 2-D arms in the plane; 3-D arms from above and the side."""
    targets, reached = result.arrays["targets"], result.arrays["reached"]
    n = min(len(targets), max_points)
    targets, reached = targets[:n], reached[:n]
    moved = ~np.isnan(reached).any(axis=1)
    err_mm = 1000.0 * np.linalg.norm(np.where(moved[:, None], reached - targets, 0.0), axis=1)
    views = (
        [(0, 1, "x (m)", "y (m)")] if targets.shape[1] == 2 else [(0, 1, "x (m)", "y (m)"), (0, 2, "x (m)", "z (m)")]
    )
    fig = Figure(figsize=(5.5 * len(views) + 4, 5), layout="constrained")
    axes = fig.subplots(1, len(views) + 1, width_ratios=[1.3] * len(views) + [1])
    for ax, (i, j, xl, yl) in zip(axes[:-1], views, strict=True):
        ax.scatter(
            targets[moved, i], targets[moved, j], s=14, facecolors="none", edgecolors="0.4", lw=0.7, label="target"
        )
        sc = ax.scatter(
            reached[moved, i], reached[moved, j], s=14, c=err_mm[moved], cmap="viridis", marker="x", label="reached"
        )
        segments = np.stack([targets[moved][:, [i, j]], reached[moved][:, [i, j]]], axis=1)
        ax.add_collection(LineCollection(segments, colors="0.6", linewidths=0.5))
        if (~moved).any():
            ax.scatter(targets[~moved, i], targets[~moved, j], s=18, color="tab:red", marker="o", label="unsolved")
        ax.set_xlabel(xl)
        ax.set_ylabel(yl)
        ax.set_aspect("equal", adjustable="datalim")
        ax.legend(loc="upper right", fontsize=7)
        _draw_arms(ax, result, i, j)
    fig.colorbar(sc, ax=axes[len(views) - 1], label="error (mm)")
    hist = axes[-1]
    errs = err_mm[moved]
    positive = errs[errs > 0]
    if positive.size and positive.max() / positive.min() > 100:
        bins = np.logspace(np.log10(positive.min()), np.log10(positive.max()), 30)
        hist.set_xscale("log")
        hist.hist(positive, bins=bins, color="tab:blue")
    else:
        hist.hist(errs, bins=30, color="tab:blue")
    hist.set_xlabel("positioning error (mm)")
    hist.set_ylabel("targets")
    m = result.metrics.get("pos_err_mean_mm")
    hist.set_title(f"mean {m:.3g} mm" if m is not None else "")
    fig.suptitle(_title(result), fontsize=10)
    return fig


def _draw_arms(ax, result: RunResult, i: int, j: int, n: int = 3) -> None:
    """A few of the postures the controller chose, drawn as the arm (base to hand)."""
    links = result.arrays.get("arms")
    if links is None or not len(links):
        return
    for pts in links[:n]:
        ax.plot(pts[:, i], pts[:, j], "-o", color="tab:orange", lw=1.5, ms=3, alpha=0.8)
    ax.plot([], [], "-o", color="tab:orange", label="arm (3 postures)")
    ax.legend(loc="upper right", fontsize=7)


def curve_figure(result: RunResult) -> Figure:
    """Every history column against the first, one panel each; log scale where it spans decades."""
    columns = list(result.history)
    x_name, ys = columns[0], columns[1:]
    fig = Figure(figsize=(6, 2.4 * max(1, len(ys)) + 0.6), layout="constrained")
    axes = np.atleast_1d(fig.subplots(max(1, len(ys)), 1, sharex=True))
    x = result.history[x_name]
    for ax, name in zip(axes, ys, strict=False):
        y = np.asarray(result.history[name], dtype=float)
        ax.plot(x, y, lw=1.2)
        finite = y[np.isfinite(y)]
        if finite.size and finite.min() > 0 and finite.max() / finite.min() > 100:
            ax.set_yscale("log")
        ax.set_ylabel(name)
        ax.grid(alpha=0.3)
    calls = result.history.get("plant_calls")
    events = list(result.spec.perturb)
    if calls is not None and len(calls) and events:  # the wear and tear, where the plant's clock met it
        for e in events:
            met = np.flatnonzero(np.asarray(calls) >= e.at)
            if len(met):
                for ax in axes:
                    ax.axvline(x[met[0]], color="tab:red", ls="--", lw=0.8)
                axes[0].annotate(e.kind, (x[met[0]], 1.0), xycoords=("data", "axes fraction"), fontsize=7,
                                 color="tab:red", ha="left", va="top")  # fmt: skip
    axes[-1].set_xlabel(x_name)
    fig.suptitle(_title(result), fontsize=10)
    return fig


def claims_figure(rows: list[tuple[str, Claim]], title: str) -> Figure:
    """A section's claims, a row each, in units of each claim's threshold (0, the dashed line;
    the claim's side to the right): its estimate (a dot) and the one-sided confidence bound
    beside it (a bar from the estimate to the bound; none for a claim without one). Positions
    are clipped to ±1.5 thresholds (an arrowhead marks a clipped one)."""
    from nrc_cli.confidence import side_of

    def at(c: Claim, v: float) -> float:
        scale = abs(c.threshold) or abs(c.estimate) or 1.0
        return (v - c.threshold) / scale * (1 if side_of(c.op) == "lower" else -1)

    colours = {"holds": "#176f2c", "unresolved": "#0a6c80", "failed": "#b00020", "now holds": "#8250df"}
    fig = Figure(figsize=(6.4, 0.32 * len(rows) + 1.0))
    ax = fig.add_subplot()
    for y, (_, c) in enumerate(rows):
        colour = colours.get(c.status, "#9a6700")
        x = at(c, c.estimate)
        if c.bound is not None and math.isfinite(c.bound):
            b = at(c, c.bound)
            ax.plot(np.clip([x, b], -1.5, 1.5), [y, y], color=colour, lw=2.5, alpha=0.6)
        ax.plot(np.clip(x, -1.5, 1.5), y, "o" if abs(x) <= 1.5 else ">" if x > 0 else "<", color=colour)
    ax.axvline(0.0, color="k", ls="--", lw=0.8)
    ax.set_yticks(range(len(rows)), [label for label, _ in rows], fontsize=7)
    ax.set_ylim(len(rows) - 0.5, -0.5)
    ax.set_xlim(-1.6, 1.6)
    ax.set_xlabel("(estimate or bound - threshold) / |threshold|, on the claim's side to the right")
    ax.set_title(title, fontsize=9)
    fig.tight_layout()
    return fig
