"""Build script of the grid_bus ROS 2 package (ament_python; colcon and pip both use it)."""
from glob import glob

from setuptools import find_packages, setup

PACKAGE = "grid_bus"

setup(
    name=PACKAGE,
    version="0.1.0",
    packages=find_packages(exclude=["test"]),
    data_files=[
        ("share/ament_index/resource_index/packages", [f"resource/{PACKAGE}"]),
        (f"share/{PACKAGE}", ["package.xml"]),
        (f"share/{PACKAGE}/launch", glob("launch/*.py")),
    ],
    # (ANDES, pinned in scripts/requirements.lock, is a test dependency only: the tests compare the
    # importers and the power flow against it; docs/import.md)
    install_requires=["setuptools", "numpy", "scipy", "numba", "pyyaml"],
    zip_safe=True,
    maintainer="wind-park emulator developers",
    maintainer_email="dev@wind-emulator.invalid",
    description="Grid half of the wind-park emulator: network, power flow, faults, machines, grid-bus node.",
    license="Apache-2.0",
    entry_points={
        "console_scripts": [
            "grid_bus = grid_bus.node:main",
        ],
    },
)
