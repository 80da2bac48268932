"""The behaviour of seeded episodes is unchanged by refactors (issue 18's hash test): the
fingerprints of :mod:`tests.trajectory_fingerprint` equal the ones recorded on the code before
the env was split into task and plumbing (commit 7be37f6, ``python -m
tests.trajectory_fingerprint``)."""

from trajectory_fingerprint import rounded_digests

#: Recorded before the refactor (values rounded to 6 significant digits, see the module).
RECORDED = {
    "default/seed0": "0c4c927de0360904",
    "default/seed3": "351cc0620514d6db",
    "randomized_realistic/seed0": "67f9453d1b53dd5c",
    "randomized_realistic/seed3": "277f61aab4985a59",
    "rough/seed0": "7584d718c12f1ae7",
    "rough/seed3": "f0fca356a600fd8f",
    "grouser/seed0": "711eb4f093b19561",
    "grouser/seed3": "bfa17de823acb15f",
    "mars_gravity/seed0": "068d9c4cdf230d30",
    "mars_gravity/seed3": "7a44433bc622488b",
}


def test_seeded_episodes_unchanged():
    assert rounded_digests() == RECORDED
