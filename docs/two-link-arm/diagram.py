"""Draws docs/two-link-arm/diagram.png, the wiring of TwoLinkArm.ssp. The boxes and the
connections' labels come from the system's record (fxsmc.fmi.systems.TWO_LINK_ARM; the
script checks that every connection is drawn once); where each box sits and how each group
of connections is routed is set here by hand. Run: python docs/two-link-arm/diagram.py"""
from collections import defaultdict
from pathlib import Path

from fxsmc.fmi.systems import TWO_LINK_ARM
from fxsmc.results import plots

PLACE = {"reference1": (0.9, 3.3), "reference2": (0.9, 0.7), "controller1": (3.7, 3.3),
         "controller2": (3.7, 0.7), "torque": (7.0, 2.0), "arm": (10.3, 2.0)}
W, H = 2.0, 1.0
# (from, to) -> the route's points and where its label goes (index of the segment)
ROUTES = {
    ("reference1", "controller1"): ([(1.9, 3.3), (2.7, 3.3)], 0),
    ("reference2", "controller2"): ([(1.9, 0.7), (2.7, 0.7)], 0),
    ("controller1", "torque"): ([(4.7, 3.15), (5.4, 3.15), (5.4, 2.25), (6.0, 2.25)], 1),
    ("controller2", "torque"): ([(4.7, 0.85), (5.4, 0.85), (5.4, 1.75), (6.0, 1.75)], 1),
    ("torque", "controller1"): ([(6.6, 2.5), (6.6, 3.45), (4.7, 3.45)], 1),
    ("torque", "controller2"): ([(6.6, 1.5), (6.6, 0.55), (4.7, 0.55)], 1),
    ("torque", "arm"): ([(8.0, 2.25), (9.3, 2.25)], 0),
    ("arm", "torque"): ([(9.3, 1.75), (8.0, 1.75)], 0),
    ("arm", "controller1"): ([(10.3, 2.5), (10.3, 4.3), (3.7, 4.3), (3.7, 3.8)], 1),
    ("arm", "controller2"): ([(10.3, 1.5), (10.3, -0.3), (3.7, -0.3), (3.7, 0.2)], 1),
}


def main(path=Path(__file__).with_name("diagram.png")):
    plt = plots.pyplot("the diagram")
    groups = defaultdict(list)
    for (a, av), (b, bv) in TWO_LINK_ARM.connections:
        groups[(a, b)].append(av if av == bv else f"{av} → {bv}")
    if set(groups) != set(ROUTES):
        raise SystemExit(f"connections without a route: {set(groups) ^ set(ROUTES)}")
    fig, ax = plt.subplots(figsize=(12.5, 6.2))
    for name, (x, y) in PLACE.items():
        model = TWO_LINK_ARM.components[name].fmu_file("native")
        ax.add_patch(plt.Rectangle((x - W / 2, y - H / 2), W, H, fc="#eef3fb", ec="#2a4d8f",
                                   lw=1.5))
        ax.text(x, y + 0.13, name, ha="center", va="center", fontsize=11, weight="bold")
        ax.text(x, y - 0.2, model, ha="center", va="center", fontsize=7.5)
    for key, (points, at) in ROUTES.items():
        xs, ys = zip(*points)
        ax.plot(xs[:-1], ys[:-1], color="#444", lw=1.1)
        ax.annotate("", xy=points[-1], xytext=points[-2],
                    arrowprops=dict(arrowstyle="-|>", color="#444", lw=1.1))
        (x0, y0), (x1, y1) = points[at], points[at + 1]
        ax.text((x0 + x1) / 2, (y0 + y1) / 2, "\n".join(groups[key]), fontsize=7,
                ha="center", va="center", bbox=dict(fc="white", ec="none", alpha=0.9, pad=1))
    ax.text(7.0, 1.25, "tau = M^(q) v + C^(q,q') q' + G^(q) + B^ q'", fontsize=7.5,
            ha="center", style="italic")
    ax.text(10.3, 1.25, "M q'' + C q' + G + B q' = tau + d", fontsize=7.5, ha="center",
            style="italic")
    ax.set_xlim(-0.3, 11.6)
    ax.set_ylim(-0.7, 4.7)
    ax.set_aspect("equal")
    ax.axis("off")
    ax.set_title("TwoLinkArm.ssp: one FixedTimeSMC per joint (input_gain 1, f unconnected) "
                 "commands its joint's acceleration v; the computed-torque block turns both "
                 "into torques", fontsize=9.5)
    plots.save(fig, path, dpi=120)
    return path


if __name__ == "__main__":
    print(main())
