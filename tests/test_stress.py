"""`ssilvb stress --quick` passes, and the stress checks do catch a broken invariant."""
from __future__ import annotations

from pathlib import Path

from harness import stress

DATA = Path(__file__).resolve().parent / "data"


def test_quick_set_passes(device, tmp_path):
    results = stress.run_stress(stress.quick_cases(), tmp_path, progress=lambda s: None)
    failed = [(c.name, p) for c, p, _ in results if p]
    assert not failed, failed
    assert len(results) >= 25


def test_a_broken_effect_is_caught_shrunk_and_written(device, tmp_path):
    case = stress.Case("nan-effect", 20, 10)
    problems = stress.check(case, device, DATA / "nan.fx")
    assert any("non-finite" in p for p in problems)
    small = stress.shrink(case, device, DATA / "nan.fx")
    assert (small.width, small.height) == (1, 1)  # every size fails: the smallest is written
    out = stress.write_failure(small, problems, tmp_path)
    assert (out / "case.json").is_file() and (out / "capture.json").is_file() and (out / "raw_depth.npy").is_file()
