"""What the install tests share: every CLI with the extra it needs, and the extras' heavy
modules (tests/doors/test_cli.py, tests/doors/test_extras.py, tests/test_wheel.py)."""

CLIS = {
    # module: (arguments, the install just below its extra, missing module, extra named)
    "doors.urdf": (["--format", "mjcf"], "learning", "mujoco", "physics"),
    "doors.generate": (["--n", "1", "--out", "store"], "sim", "zarr", "data"),
    "doors.inspect": (["store"], "sim", "zarr", "data"),
    "doors.show": (["store", "--out", "sheet.png"], "data", "matplotlib", "learning"),
    "planning.rollout": ([], "core", "pinocchio", "sim"),
    "learning.train": ([], "data", "torch", "learning"),
    "learning.evaluate": (["--run", "run"], "sim", "zarr", "learning"),
    "learning.adapt": (["--run", "run"], "sim", "torch", "learning"),
    "learning.experiments": ([], "sim", "zarr", "learning"),
    "learning.report": ([], "sim", "matplotlib", "learning"),
    "learning.frontend": ([], "data", "torch", "learning"),
    "bench": ([], "sim", "tqdm", "data"),
    "bench.physics": ([], "learning", "scipy", "data,physics,dev"),
    "bench.bench_engine": ([], "sim", "zarr", "data"),
    "bench.executors": ([], "sim", "tqdm", "data,physics"),
    "bench.renderers": ([], "data", "torch", "learning"),
    "bench.bench_generate": ([], "sim", "zarr", "data"),
    "bench.bench_rewards": ([], "core", "pinocchio", "sim"),
    "bench.bench_env": ([], "data", "gymnasium", "gym"),
    "bench.bench_training": ([], "data", "torch", "learning"),
    "bench.probe_encoders": ([], "data", "torch", "learning"),
    "bench.grid_schedule": ([], "data", "torch", "learning"),
    "bench.readout": ([], "data", "torch", "learning"),
    "bench.profile_training": ([], "data", "torch", "learning"),
    "bench.grid_projection": ([], "data", "torch", "learning"),
    "bench.slider_release": ([], "learning", "pybullet", "physics"),
    "bench.mechanisms": ([], "data", "matplotlib", "learning"),
    "bench.store_size": (["store"], "sim", "zarr", "data"),
    "bench.store_diff": (["store"], "sim", "zarr", "data"),
    "bench.slider_miss": ([], "data", "pybullet", "physics"),
}

HEAVY = (
    "pinocchio", "ruckig", "torch", "pyrender", "trimesh", "yourdfpy", "zarr", "matplotlib",
    "gymnasium",
)  # fmt: skip
"""Modules of the extras, none of which the core install may bring."""
