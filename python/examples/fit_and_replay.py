"""Fits a MotionBERT swing given as a numpy array, then replays it with MuJoCo's Python bindings
when they are installed. Run: PYTHONPATH=build/python python3 python/examples/fit_and_replay.py"""
import numpy as np

import kinefit

keypoints = np.load("../shared/data/motionbert_baseball_277f_h36m17.npy")  # (277, 17, 3), y down
result = kinefit.fit(keypoints, up="-y", fps=30, contacts=True)
print(result.qpos.shape, result.qpos_names[7:10], f"link error {result.mean_link_angle_deg:.2f} deg")
print({c["name"]: "pass" if c["pass"] else "FAIL" for c in result.physics["checks"]})
try:
    import mujoco
except ImportError:
    print("no mujoco module: pip install mujoco to replay")
else:
    model = mujoco.MjModel.from_xml_path(result.model.path)
    data = mujoco.MjData(model)
    for qpos in result.qpos:  # the same qpos order: replay it, render it, feed it to a policy
        data.qpos[:] = qpos
        mujoco.mj_forward(model, data)
    print("replayed", len(result.qpos), "frames; last pelvis height", data.qpos[2])
