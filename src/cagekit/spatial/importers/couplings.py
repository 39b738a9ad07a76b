"""Rule 3 of :mod:`.tree`, couplings and loops: closed loops are refused; the linear couplings q_a = offset +
ratio q_b of a :class:`~.tree.Tree` become a joint that follows an earlier one of its finger, or one input
shared by two fingers."""

from __future__ import annotations

from cagekit.errors import UserError


def _refuse_loops(loops: list, src: str) -> None:
    """A closed loop (MJCF connect / weld equality) is refused, naming the joints on it."""
    for c in loops:
        raise UserError(f"closed kinematic loop ({c[0]}) through joints {', '.join(c[1])}: cagekit models serial "
                        "chains only", source=src)


def _couplings(couplings: list, where: dict, src: str):
    """(shared_names [(b, a)]: joints of two fingers sharing one input, follows {follower: (driver's chain index,
    ratio, offset)}) of the couplings ``(a, b, ratio, offset)`` between joints of the palm's fingers (``where``:
    {joint: (finger, chain index)}); the others are refused."""
    shared_names, follows = [], {}
    for c in couplings:
        a, b, ratio, offset = c
        if a not in where or b not in where:
            continue
        (fa, ja), (fb, jb) = where[a], where[b]
        what = f"joints {a} and {b} are coupled (q_{a} = {offset:g} + {ratio:g} q_{b})"
        if fa != fb:
            if abs(ratio - 1.0) > 1e-12 or abs(offset) > 1e-12:
                raise UserError(f"{what}; across fingers cagekit imports only ratio 1 and no offset (one shared "
                                "input)", source=src)
            shared_names.append((b, a))
            continue
        if ratio == 0:
            raise UserError(f"{what}: a zero ratio holds {a} fixed; not imported", source=src)
        if jb < ja:  # a follows the earlier b
            follower, driver, r, o = a, b, ratio, offset
        else:  # b follows the earlier a: q_b = (q_a - offset) / ratio
            follower, driver, r, o = b, a, 1.0 / ratio, -offset / ratio
        if follower in follows or driver in follows:
            raise UserError(f"{what}: chained or repeated couplings in one finger are not imported", source=src)
        follows[follower] = (where[driver][1], r, o)
    if set(follows) & {n for pair in shared_names for n in pair}:
        raise UserError("a joint both coupled within its finger and shared with another finger is not imported",
                        source=src)
    return shared_names, follows


def _shared_inputs(shared_names: list, chains: list, where: dict, follows: dict) -> list:
    """The hand file's ``shared_inputs``: per shared pair, its two joints' [finger, coordinate] (a coordinate: the
    finger's motorised joints before it)."""

    def coordinate(name):  # chain index -> the finger's coordinate (motorised joints before it)
        k, i = where[name]
        return [k, sum(1 for j in chains[k][:i] if j.name not in follows)]

    return [[coordinate(b), coordinate(a)] for b, a in shared_names]
