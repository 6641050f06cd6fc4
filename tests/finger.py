"""The two-link tendon finger of the paper's section III.C, in the geometry of interface.md."""

from sc_casadi import Chain, Flexure, Force, Link, Point, Pose, Tendon

PAD_FORCE = (0.5, 0.0)
TENSION = 10.0


def finger(model="smooth_curvature", n=3, segments=16):
    kw = {"model": model, "n": n, "segments": segments}
    return Chain(
        [
            Flexure("proximal", length=0.012, EI=1.0e-3, **kw),
            Link("proximal_link", length=0.045),
            Flexure.from_section("distal", length=0.010, E=2.0e9, width=0.01,
                                 thickness=0.00085, **kw),
            Link("distal_link", length=0.030),
        ],
        points={
            "pad": Point("distal", (0.015, 0.005)),
            "tip": Point("distal_link", (0.0, 0.0)),
            "t0": Point("base", (-0.005, 0.005)),
            "t1": Point("proximal", (0.0, 0.005)),
            "t2": Point("proximal", (0.045, 0.005)),
            "t3": Point("distal", (0.0, 0.005)),
            "t4": Point("distal", (0.022, 0.005)),
        },
        base=Pose.from_deg(0.0, 0.0, 90.0),
    )


def finger_loads(pad_force=True):
    loads = [Tendon(TENSION, ("t0", "t1", "t2", "t3", "t4"))]
    if pad_force:
        loads.append(Force("pad", PAD_FORCE))
    return loads


FINGER_LENGTH = 0.012 + 0.045 + 0.010 + 0.030
