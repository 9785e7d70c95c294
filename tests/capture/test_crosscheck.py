"""The independent cross-check: Embree, casting its own rays over a triangulation of the scene, reproduces the
committed Mitsuba references within their noise, and it notices when the scene it is given is not the one the
capture was rendered from."""
from __future__ import annotations

import json

import pytest

from conftest import REPO
from harness.capture.crosscheck import crosscheck
from harness.capture.scene import SCENE_DIR
from harness.errors import CaptureError

FENCE = REPO / "captures" / "fence"


def test_embree_agrees_with_the_committed_references():
    ao, indirect = crosscheck(FENCE, stride=4, spp=64)
    assert ao.agrees and indirect.agrees, (str(ao), str(indirect))
    assert ao.pixels > 2500
    # Both standard errors are honest: the z-scores are about unit size, not tiny (sigmas far too loose).
    assert 0.5 < ao.rms_z < 1.6 and 0.5 < indirect.rms_z < 1.6


def _changed(tmp_path, change):
    s = json.loads((SCENE_DIR / "fence.json").read_text())
    change(s["objects"])
    p = tmp_path / "fence.json"
    p.write_text(json.dumps(s))
    return p


def test_a_darker_wall_is_noticed(tmp_path):
    scene = _changed(tmp_path, lambda objs: objs[1].update(albedo=[0.72, 0.7, 0.68]))  # 10 % darker
    ao, indirect = crosscheck(FENCE, scene, stride=4, spp=64)
    assert ao.agrees and not indirect.agrees


def test_balusters_moved_by_half_their_width_are_noticed(tmp_path):
    def shift(objs):
        for o in objs[3:]:
            o["lo"][0] -= 0.03
            o["hi"][0] -= 0.03
    ao, indirect = crosscheck(FENCE, _changed(tmp_path, shift), stride=4, spp=64)
    assert not ao.agrees and not indirect.agrees


def test_scenes_with_spheres_are_refused():
    with pytest.raises(CaptureError, match="spheres"):
        crosscheck(REPO / "captures" / "demo-room", stride=8, spp=4)


@pytest.mark.parametrize("kwargs, message", [({"stride": 0}, "--stride must be 1 to 64"),
                                             ({"spp": 9}, "square of an even number")])
def test_bad_settings_are_refused(kwargs, message):
    with pytest.raises(CaptureError, match=message):
        crosscheck(FENCE, **kwargs)
