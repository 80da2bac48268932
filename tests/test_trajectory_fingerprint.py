"""The behaviour of seeded episodes is unchanged by refactors (issue 18's hash test): the
fingerprints of :mod:`tests.trajectory_fingerprint` equal the recorded ones (``python -m
tests.trajectory_fingerprint``; first recorded before the env was split into task and plumbing,
commit 7be37f6, re-recorded when the default physics step changed)."""

from trajectory_fingerprint import rounded_digests

#: Recorded when the default physics step became 1/120 s with the implicit slip damping (the
#: speed round; before it, at 1/240 s, the digests of commit 7be37f6 held from issue 18 on).
RECORDED = {
    "default/seed0": "44a64097f6855e7c",
    "default/seed3": "75d069bc7cd3a10c",
    "randomized_realistic/seed0": "44d9552df94ae1f2",
    "randomized_realistic/seed3": "2111d0028522b2bc",
    "rough/seed0": "8eb95a25c14f25ae",
    "rough/seed3": "3b3049e063b78038",
    "grouser/seed0": "0576dff839a9676d",
    "grouser/seed3": "bbc5c8b24181569a",
    "mars_gravity/seed0": "c691cb6c7f69075b",
    "mars_gravity/seed3": "b016f0a6ba7f528a",
}


def test_seeded_episodes_unchanged():
    assert rounded_digests() == RECORDED
