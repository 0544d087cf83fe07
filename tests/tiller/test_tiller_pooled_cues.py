"""Node 1 and the panicle base pooled over the slicings: the place most slicings' surest cue gives,
taken by every slicing, and flagged where the slicings give more than one."""

from __future__ import annotations

import numpy as np

from cereal3d.tiller.organs import FLAG_GROUPS, Organs
from cereal3d.tiller.pooled_cues import with_pooled_cues
from fixtures.tiller_hand_built import tiller_params

BASE = np.array([0.0, 0.0, 1100.0])
TIP = np.array([0.0, 0.0, 1300.0])


def _organs(node_1: float, rings: tuple[float, ...] = (), flags: dict[str, tuple[str, ...]] | None = None,
            base: np.ndarray = BASE) -> Organs:
    """A slicing's organs along a straight stem on the z axis: node 1 at z = `node_1`, rings seen
    where node 1 was sought at `rings` (score 1.2), the panicle from `base` to TIP."""
    landmarks = {"stem_base": np.zeros(3), "node_1": np.array([0.0, 0.0, node_1]), "panicle_base": base,
                 "panicle_tip": TIP}
    all_flags = {group: () for group in FLAG_GROUPS} | (flags or {})
    return Organs(landmarks, np.zeros(0, int), [], all_flags, tuple((np.array([0.0, 0.0, z]), 1.2) for z in rings))


def test_node_1_is_the_ring_most_slicings_see_even_where_a_slicing_missed_it():
    """Two slicings see node 1's ring at 760 mm; on the other three it falls short of the
    threshold and they take node 1 from the sheath's widening, 90 mm higher and in doubt. Every
    slicing takes the ring, the widening's doubt cleared, unflagged; flagged slicings_disagree
    where one of them found node 1 there by a cue not in doubt."""
    widening = {"node_1": ("sheath_start_ambiguous",)}
    organs = [_organs(760.0, (760.0,)), _organs(758.0, (758.0,)), *(_organs(851.0, flags=widening) for _ in range(3))]
    pooled = with_pooled_cues(organs, tiller_params())
    assert all(np.array_equal(o.landmarks["node_1"], [0.0, 0.0, 760.0]) for o in pooled)
    assert all(o.flags["node_1"] == () for o in pooled)
    sure_elsewhere = [*organs[:4], _organs(851.0)]  # the fifth's own cue held, 90 mm higher
    assert all(o.flags["node_1"] == ("slicings_disagree",) for o in with_pooled_cues(sure_elsewhere, tiller_params()))


def test_rings_at_two_places_give_the_one_most_slicings_see_flagged():
    """One slicing sees a ring at 995 mm, four one at 1058: 1058 on every slicing, flagged
    slicings_disagree (a majority is no proof)."""
    organs = [_organs(995.0, (995.0,)), *(_organs(1058.0, (1058.0,)) for _ in range(4))]
    pooled = with_pooled_cues(organs, tiller_params())
    assert all(o.landmarks["node_1"][2] == 1058.0 and o.flags["node_1"] == ("slicings_disagree",) for o in pooled)


def test_the_panicle_base_is_where_a_slicings_neck_cues_agree():
    """The first slicing's colour change and narrowing agree at 1100 mm; the others' do not, and
    their bases (flagged panicle_base_ambiguous) lie 15 to 30 mm later. Every slicing takes 1100,
    no longer flagged. Without a slicing whose cues agree, every slicing takes the base that most
    of them give (within panicle_base_cues_mm of the first), still flagged, and flagged
    slicings_disagree for the one beyond."""
    ambiguous = {"panicle": ("panicle_base_ambiguous",)}
    late = [_organs(760.0, (760.0,), ambiguous, BASE + [0.0, 0.0, dz]) for dz in (15.0, 16.0, 30.0, 31.0)]
    pooled = with_pooled_cues([_organs(760.0, (760.0,)), *late], tiller_params())
    assert all(np.array_equal(o.landmarks["panicle_base"], BASE) and o.flags["panicle"] == () for o in pooled)
    kept = with_pooled_cues(late, tiller_params())
    assert [o.landmarks["panicle_base"][2] for o in kept] == [1115.0, 1115.0, 1115.0, 1115.0]
    assert all(o.flags["panicle"] == ("panicle_base_ambiguous", "slicings_disagree") for o in kept)
