"""``cagekit plot underactuated WHAT``: the under-actuated figures (issue 6)."""

from __future__ import annotations

from cagekit.cli._args import add_command


def register(sub) -> None:
    p = add_command(sub, "underactuated", help="tendon hands: free-swing closing, closing study, cage space",
                    description="Figures of under-actuated tendon hands. 'swing': finger poses along the "
                                "free-swing path of HAND (default builtin:t42) or of the best design of a "
                                "passive sweep (--results). 'study': the dissertation's case study, a tendon "
                                "finger closing on a circle against a static thumb (builtin:t42b), energy "
                                "maps at several tendon inputs. 'cage': the caging configurations and the "
                                "caged object-contact space for a circle of --radius.", raw=False)
    p.add_argument("what", choices=["swing", "study", "cage"])
    p.add_argument("hand", nargs="?", default=None, help="hand file or builtin:NAME (default builtin:t42; "
                                                         "builtin:t42b for 'study')")
    p.add_argument("--results", default=None, help="passive sweep SQLite: draw its best design instead")
    p.add_argument("--radius", type=float, default=0.2, help="circle radius for 'cage' (default 0.2)")
    p.add_argument("--object", default=None, help="object spec for 'study' (default circle:radius=0.15)")
    p.add_argument("--out", default=None, help="output image (default underactuated_WHAT.png)")
    p.set_defaults(func=run)


def run(args) -> int:
    import math

    from cagekit.errors import UserError
    from cagekit.geometry.shapes import parse_object
    from cagekit.kinematics.handfile import load_hand
    from cagekit.plotting import underactuated as up

    from cagekit.cli._args import check_output_path

    out = args.out or f"underactuated_{args.what}.png"
    check_output_path(out, "--out")
    if args.results:
        from cagekit.design.store import SweepStore

        st = SweepStore.open(args.results)
        try:
            if st.meta().get("kind") != "passive":
                raise UserError("is not a passive sweep", source=args.results)
            rows = [r for r in st.designs() if r["score"] is not None]
            config = st.meta().get("config") or {}
        finally:
            st.close()
        if not rows:
            raise UserError("holds no scored designs", source=args.results)
        from cagekit.underactuated.passive import palm_width

        design = dict(max(rows, key=lambda r: r["score"])["params"])
        design["p_w"] = palm_width(design["p_w"], config)  # the figures take the whole palm width
    else:
        design = load_hand(args.hand or ("builtin:t42b" if args.what == "study" else "builtin:t42"))
    if args.what == "swing":
        if not isinstance(design, dict) and not any(getattr(f, "coupling", None) is not None for f in design.fingers):
            raise UserError("the hand has no tendon-driven (coupled) finger, so it has no free-swing path to draw; "
                            "give a tendon hand such as builtin:t42, or --results of a passive sweep",
                            source=design.source or design.name)
        up.plot_free_swing(design, path=out)
    elif args.what == "cage":
        if not (math.isfinite(args.radius) and args.radius > 0):
            raise UserError(f"must be a positive number, got {args.radius}", source="--radius")
        up.plot_cage_space(_design_params(design) if not isinstance(design, dict) else design, args.radius,
                           path=out)
    else:
        from cagekit.underactuated.casestudy import closing_study

        shape = parse_object(args.object) if args.object else None
        up.plot_closing_study(closing_study(design, shape), path=out)
    print(f"wrote {out}")
    return 0


def _design_params(hand) -> dict:
    """Passive-design parameters of a symmetric two-finger tendon hand (its right finger)."""
    from cagekit.errors import UserError

    f = hand.fingers[0]
    c = getattr(f, "coupling", None)
    if c is None or f.n_joints != 2 or hand.palm_width is None:
        raise UserError("'cage' needs a symmetric two-link tendon hand (palm_width + finger with coupling) or "
                        "--results of a passive sweep", source=hand.source or hand.name)
    return {"r_p": c.pulley_radii[0], "r_d": c.pulley_radii[1], "k_p": c.stiffness[0], "k_d": c.stiffness[1],
            "l_p": f.joints[0].length, "l_d": f.joints[1].length, "p_w": hand.palm_width}
