"""The Python module against the CLI: the same qpos bit for bit, errors with the CLI's message,
numpy arrays in and out, and fits on several threads at once with the GIL released."""

import json
import os
import subprocess
import threading
import time

import numpy as np
import pytest

import kinefit

CLI = os.environ.get("KINEFIT_CLI", "kinefit")
SHARED = os.environ.get("KINEFIT_SHARED_DIR", os.path.join(os.path.dirname(__file__), "..", "..", "..", "shared"))
BASEBALL = os.path.join(SHARED, "data", "motionbert_baseball_277f_h36m17.npy")


def run_cli(*args):
    done = subprocess.run([CLI, *args], capture_output=True, text=True)
    assert done.returncode == 0, done.stdout + done.stderr
    return done


@pytest.fixture(scope="module")
def synthetic(tmp_path_factory):
    """A 60-frame motion of the humanoid seen as h36m17 keypoints, as `kinefit synth` writes it."""
    out = tmp_path_factory.mktemp("synth")
    run_cli("synth", "--out", str(out), "--frames", "60", "--seed", "2", "--format", "npy", "--quiet")
    return out / "keypoints.npy"


def test_model_describes_joints_ranges_and_columns():
    model = kinefit.Model("mjcf/humanoid.xml", layout="h36m17")
    assert model.nq == len(model.qpos_names) == 50
    assert model.qpos_names[:3] == ["root_x", "root_y", "root_z"]
    assert model.joint_names[0] == "root" and model.joints[0].type == "free"
    knee = next(j for j in model.joints if j.name == "knee_r_flexion")
    assert knee.limited and knee.range == pytest.approx((np.radians(-5), np.radians(135)), abs=1e-4)
    assert model.qpos_names[knee.qpos] == "knee_r_flexion"
    assert len(model.keypoint_names) == 17
    assert "knee_r_flexion" in model.describe()


def test_fit_of_an_array_and_of_its_file_equal_the_cli_bit_for_bit(synthetic, tmp_path):
    run_cli("fit", str(synthetic), "--out", str(tmp_path / "cli"), "--ground", "0", "--quiet")
    cli = np.load(tmp_path / "cli" / "qpos.npy")
    from_file = kinefit.fit(synthetic, ground="0")
    from_array = kinefit.fit(np.load(synthetic), ground="0")
    assert from_file.qpos.dtype == np.float64 and from_file.qpos.shape == (60, 50)
    assert np.array_equal(from_file.qpos, cli)
    assert np.array_equal(from_array.qpos, cli)
    assert from_file.qpos_names == kinefit.Model().qpos_names
    assert from_file.link_angle.shape == (60,) and from_file.link_angle.max() < 0.01  # its own motion


def test_a_real_recording_in_camera_axes_fits_like_the_cli(tmp_path):
    if not os.path.exists(BASEBALL):
        pytest.skip("../shared is absent")
    run_cli("fit", BASEBALL, "--up", "-y", "--out", str(tmp_path / "cli"), "--quiet")
    result = kinefit.fit(np.load(BASEBALL), up="-y", fps=30)
    assert np.array_equal(result.qpos, np.load(tmp_path / "cli" / "qpos.npy"))
    cli_report = json.loads((tmp_path / "cli" / "fit.json").read_text())
    assert result.report["totals"]["mean_link_angle_deg"] == cli_report["totals"]["mean_link_angle_deg"]
    assert result.ground["reliable"] is True
    assert {c["name"] for c in result.physics["checks"]} >= {"floor_penetration", "self_penetration", "jitter"}
    # A lifter's bone lengths spread: the automatic jitter cap applies; 0 turns it off.
    automatic = result.report["jitter_cap"]
    assert automatic["automatic"] is True and automatic["max_ratio"] == 1.0
    assert automatic["before"] > 1.0 >= automatic["after"]
    uncapped = kinefit.fit(BASEBALL, up="-y", jitter_cap=0)
    assert uncapped.report["jitter_cap"] is None
    given = kinefit.fit(BASEBALL, up="-y", jitter_cap="1.1")
    assert given.report["jitter_cap"]["automatic"] is False and given.report["jitter_cap"]["max_ratio"] == 1.1
    for bad in ["often", -1, None, True]:
        with pytest.raises(kinefit.Error, match="jitter.cap"):
            kinefit.fit(BASEBALL, up="-y", jitter_cap=bad)


def test_layout_auto_reads_a_pose2sim_trc():
    trc = os.path.join(SHARED, "data", "pose2sim_demo_participant1_static_12f_body25b.trc")
    if not os.path.exists(trc):
        pytest.skip("../shared is absent")
    keypoints = kinefit.read_keypoints(trc, layout="auto", up="y")
    assert keypoints.layout.startswith("body25") and keypoints.frames == 12
    result = kinefit.fit(trc, layout="auto", up="y", ground="0")
    assert result.report["layout"] == keypoints.layout
    with pytest.raises(ValueError, match="holds them by position"):
        kinefit.fit(np.zeros((3, 17, 3)), layout="auto")


def test_read_keypoints_gives_the_prepared_sequence_that_fit_takes(synthetic):
    keypoints = kinefit.read_keypoints(synthetic, frames="10:-10")
    assert keypoints.xyz.shape == (40, 17, 3) and keypoints.first_frame == 10 and keypoints.units == "m"
    assert np.array_equal(kinefit.fit(keypoints).qpos, kinefit.fit(synthetic, frames="10:-10").qpos)
    with pytest.raises(ValueError, match="already read"):
        kinefit.fit(keypoints, up="-y")


def test_a_confidence_column_drops_low_confidence_points(synthetic):
    xyz = np.load(synthetic)
    confidence = np.ones(xyz.shape[:2] + (1,))
    confidence[5, 13] = 0.1  # the left wrist in frame 5
    result = kinefit.fit(np.concatenate([xyz, confidence], axis=2), min_confidence=0.5, checks=False)
    assert result.report["options"]["min_confidence"] == 0.5
    assert result.qpos.shape == (60, 50)


def test_bad_input_raises_value_error_with_the_clis_message(synthetic, tmp_path):
    cases = [
        (lambda: kinefit.fit(synthetic, up="w"), "up axis 'w' is not supported"),
        (lambda: kinefit.fit(np.zeros((5, 17, 2))), "expected an array of frames x keypoints x 3"),
        (lambda: kinefit.fit(np.zeros((5, 16, 3))), "<array>: 16 keypoints per frame; layout h36m17 has 17"),
        (lambda: kinefit.fit(str(tmp_path / "missing.npy")), "missing.npy"),
        (lambda: kinefit.fit(synthetic, algorithm="2_1"), "unknown algorithm '2_1'"),
        (lambda: kinefit.fit(synthetic, frames="300:400"), "frames 300:400 is outside the 60 frames"),
        (lambda: kinefit.Model("mjcf/nothing.xml"), "MJCF file not found"),
        (lambda: kinefit.validate(np.zeros((3, 7))), "expected an array of frames x nq = F x 50"),
        (lambda: kinefit.validate(np.zeros((3, 50)), thresholds={"max_speed": 1}), "unknown threshold 'max_speed'"),
    ]
    for call, message in cases:
        with pytest.raises(kinefit.Error, match=message.replace("(", r"\(").replace(")", r"\)")) as raised:
            call()
        assert isinstance(raised.value, ValueError)
        assert "\n" not in str(raised.value)


def test_validate_takes_an_array_or_a_file_and_the_thresholds(synthetic, tmp_path):
    result = kinefit.fit(synthetic, ground="0")
    result.write(tmp_path / "fit", export="mot", keyframe=3)
    for name in ("qpos.csv", "qpos.npy", "fit.json", "joint_angles.mot", "keyframe_3.xml"):
        assert (tmp_path / "fit" / name).is_file(), name
    assert json.loads((tmp_path / "fit" / "fit.json").read_text())["options"]["interface"] == "python"

    from_array = kinefit.validate(result.qpos, model="mjcf/humanoid.xml", ground="0")
    from_file = kinefit.validate(tmp_path / "fit" / "qpos.csv", model="mjcf/humanoid.xml", ground="0")
    assert [c["value"] for c in from_array.checks] == [c["value"] for c in from_file.checks]
    strict = kinefit.validate(result.qpos, model="mjcf/humanoid.xml", thresholds={"max_jitter": 1e-9})
    assert not next(c for c in strict.checks if c["name"] == "jitter")["pass"]
    with_keypoints = kinefit.validate(result.qpos, model="mjcf/humanoid.xml", keypoints=synthetic)
    assert "link_angle" in [c["name"] for c in with_keypoints.checks]
    with_keypoints.write(tmp_path / "validation.json")
    assert json.loads((tmp_path / "validation.json").read_text())["frames"] == 60


def test_threads_fit_at_once_with_the_same_results(synthetic):
    inputs = [np.load(synthetic)[:, :, :] + offset for offset in (0.0, 0.01, 0.02, 0.03)]
    serial = [kinefit.fit(x, checks=False).qpos for x in inputs]
    results = [None] * len(inputs)

    def work(i):
        results[i] = kinefit.fit(inputs[i], checks=False).qpos

    threads = [threading.Thread(target=work, args=(i,)) for i in range(len(inputs))]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for a, b in zip(serial, results):
        assert np.array_equal(a, b)


def test_the_gil_is_released_while_fitting(synthetic):
    # A long fit on one thread; this thread counts how long it is kept from running meanwhile.
    # With the GIL held for the whole fit, its longest wait would be the fit's duration.
    long_input = np.concatenate([np.load(synthetic), np.load(synthetic)[::-1]] * 8)  # 960 frames
    started = time.perf_counter()
    kinefit.fit(long_input, checks=False)
    duration = time.perf_counter() - started
    worker = threading.Thread(target=kinefit.fit, args=(long_input,), kwargs={"checks": False})
    worker.start()
    longest, last = 0.0, time.perf_counter()
    while worker.is_alive():
        now = time.perf_counter()
        longest, last = max(longest, now - last), now
    worker.join()
    assert longest < 0.5 * duration, f"waited {longest:.3f} s of a {duration:.3f} s fit"
