"""Build script of the wind_emulator ROS 2 package (ament_python; colcon and pip both use it)."""
from glob import glob

from setuptools import find_packages, setup

PACKAGE = "wind_emulator"

setup(
    name=PACKAGE,
    version="0.1.0",
    packages=find_packages(exclude=["test"]),
    package_data={PACKAGE: ["dds/*.xml"]},
    data_files=[
        ("share/ament_index/resource_index/packages", [f"resource/{PACKAGE}"]),
        (f"share/{PACKAGE}", ["package.xml"]),
        (f"share/{PACKAGE}/launch", glob("launch/*.py")),
        # the shipped data (config -> ../../config): scenarios, networks, turbines, generators, protection, grid codes
        *[(f"share/{PACKAGE}/config/{kind}", sorted(glob(f"config/{kind}/*")))
          for kind in ("scenarios", "networks", "turbines", "generators", "protection", "grid_codes")],
    ],
    # docs/toolchain.md: what each brings; dask ... tqdm are imported only by `wind-emulator sweep`
    install_requires=["setuptools", "numpy", "scipy", "numba", "pyyaml", "mcap", "mcap-ros2-support", "matplotlib",
                      "zstandard", "lz4", "dask", "distributed", "pyarrow", "threadpoolctl", "tqdm"],
    zip_safe=True,
    maintainer="wind-park emulator developers",
    maintainer_email="dev@wind-emulator.invalid",
    description="Fixed-speed wind generators and parks for transient-stability emulation over ROS 2.",
    license="Apache-2.0",
    entry_points={
        "console_scripts": [
            "wind-emulator = wind_emulator.cli:main",
            "turbine = wind_emulator.nodes.turbine:main",
            "park = wind_emulator.nodes.park:main",
            "emulator = wind_emulator.nodes.emulator:main",
            "recorder = wind_emulator.nodes.recorder:main",
            "player = wind_emulator.nodes.player:main",
        ],
    },
)
