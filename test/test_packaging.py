"""ROS 2 packaging: executables, entry points, launch files, colcon build (docs/architecture.md section 4, 7).

ros2cli and launch are not installable here (docs/toolchain.md), so `ros2 run` is proven
the way it works: `ament_index_python.get_package_prefix(pkg)` finds the package's index entry
under a prefix on AMENT_PREFIX_PATH, and the executable is the single executable file named
`<exe>` anywhere under `<prefix>/lib/<pkg>/` (ros2run.api.get_executable_path). Launch files are
checked by syntax and by the executables they name.
"""
import ast
import importlib
import importlib.metadata
import json
import os
import shutil
import sys
import time
from pathlib import Path

import pytest

from conftest import run_bounded

REPO = Path(__file__).resolve().parents[1]
SRC = REPO / "src"
VENV = Path(sys.prefix)
PY_SITE = f"lib/python{sys.version_info.major}.{sys.version_info.minor}/site-packages"

#: The executables docs/architecture.md section 4 and the CLI promise, per ament_python package.
EXECUTABLES = {
    "wind_emulator": ["turbine", "park", "emulator", "recorder", "player", "wind-emulator"],
    "grid_bus": ["grid_bus"],
}
#: real nodes started without their parameters: they must stop at once with exit status 2 and
#: an error naming the missing parameter (bad input stops with a precise error)
CONFIGURED_NODES = [("wind_emulator", "turbine", "bus"), ("wind_emulator", "park", "devices"),
                    ("wind_emulator", "emulator", "hosts"),
                    ("wind_emulator", "recorder", "bag_dir"), ("wind_emulator", "player", "bag_dir"),
                    ("grid_bus", "grid_bus", "network_file")]

NODE_TIMEOUT_S = 60.0      # one node start: about 1 s here; generous for discovery stalls
RESOLVE_TIMEOUT_S = 60.0   # a Python that imports ament_index_python only
COLCON_TIMEOUT_S = 540.0   # the whole build: about 65 s on 2 vCPU (the interfaces package)

#: Run in a child Python: resolve each argument "pkg" or "pkg/exe" like `ros2 run` and print
#: JSON {arg: {"prefix": ..., "paths": [...]}} (or {"error": ...}), plus AMENT_PREFIX_PATH.
RESOLVE = r"""
import json, os, sys
from ament_index_python.packages import PackageNotFoundError, get_package_prefix

def executables(prefix, pkg, exe):
    found = []
    for dirpath, _, files in os.walk(os.path.join(prefix, "lib", pkg)):
        path = os.path.join(dirpath, exe)
        if exe in files and os.path.isfile(path) and os.access(path, os.X_OK):
            found.append(path)
    return found

out = {}
for arg in sys.argv[1:]:
    pkg, _, exe = arg.partition("/")
    try:
        prefix = get_package_prefix(pkg)
    except PackageNotFoundError as exc:
        out[arg] = {"error": str(exc)}
        continue
    out[arg] = {"prefix": prefix, "paths": executables(prefix, pkg, exe) if exe else []}
print(json.dumps({"AMENT_PREFIX_PATH": os.environ.get("AMENT_PREFIX_PATH"), "resolved": out}))
"""


def declared_entry_points(package):
    """console_scripts of src/<package>/setup.py as {name: "module:function"}, read with ast."""
    tree = ast.parse((SRC / package / "setup.py").read_text())
    for node in ast.walk(tree):
        if isinstance(node, ast.Call) and getattr(node.func, "id", None) == "setup":
            for kw in node.keywords:
                if kw.arg == "entry_points":
                    scripts = ast.literal_eval(kw.value)["console_scripts"]
                    return dict((s.split("=")[0].strip(), s.split("=")[1].strip())
                                for s in scripts)
    raise AssertionError(f"src/{package}/setup.py: no setup(entry_points=...) found")


ALL_ENTRY_POINTS = [(pkg, name, target) for pkg in EXECUTABLES
                    for name, target in declared_entry_points(pkg).items()]


def resolve(args, env):
    """Run RESOLVE in the venv's Python with `env`; returns its JSON answer."""
    proc = run_bounded([sys.executable, "-c", RESOLVE, *args], env=env,
                       timeout_s=RESOLVE_TIMEOUT_S)
    assert proc.returncode == 0, f"resolver failed:\n{proc.stderr}"
    return json.loads(proc.stdout.strip().splitlines()[-1])


def assert_resolves(answer, expected_prefix, what):
    """Each "pkg/exe" resolved to `expected_prefix` and to exactly one executable file."""
    for arg, res in answer["resolved"].items():
        assert "error" not in res, (
            f"{what}: {arg}: {res.get('error')} (AMENT_PREFIX_PATH={answer['AMENT_PREFIX_PATH']})")
        assert os.path.realpath(res["prefix"]) == os.path.realpath(expected_prefix), (
            f"{what}: {arg} resolves to prefix {res['prefix']}, expected {expected_prefix}")
        pkg, _, exe = arg.partition("/")
        if exe:
            assert len(res["paths"]) == 1, (
                f"{what}: ros2 run {pkg} {exe} needs exactly one executable file named {exe!r} "
                f"under {res['prefix']}/lib/{pkg}/, found {res['paths']}")


def run_unconfigured(path, parameter, env, tmp_path):
    """Run a real node executable with a parameter file that lacks its parameters."""
    params = tmp_path / "params.yaml"
    params.write_text("/**:\n  ros__parameters:\n    packaging_probe: 1\n")
    env = dict(env, ROS_LOG_DIR=str(tmp_path / "ros_log"))
    proc = run_bounded([path, "--ros-args", "--params-file", str(params)], env=env,
                       timeout_s=NODE_TIMEOUT_S)
    output = proc.stdout + proc.stderr
    assert proc.returncode == 2, f"{path} exited {proc.returncode}:\n{output}"
    assert f"'{parameter}' is empty" in output, f"{path}: no error naming {parameter!r}:\n{output}"
    assert "Traceback" not in output, output


# ---- (a) `ros2 run` against the venv ----------------------------------------------------------

@pytest.fixture(scope="module")
def venv_resolution():
    """`ros2 run` resolution of every executable in a venv Python whose AMENT_PREFIX_PATH comes
    from the venv's .pth alone (unset in its environment)."""
    env = {k: v for k, v in os.environ.items()
           if k not in ("AMENT_PREFIX_PATH", "_ROS_WHEELS_BOOTSTRAP_COMPLETE")}
    return resolve([f"{pkg}/{exe}" for pkg, exes in EXECUTABLES.items() for exe in exes], env)


def test_ros2_run_resolves_in_venv(venv_resolution):
    assert os.path.realpath(venv_resolution["AMENT_PREFIX_PATH"]) == os.path.realpath(VENV), (
        "the venv's .pth should set AMENT_PREFIX_PATH to sys.prefix; run scripts/setup.sh")
    assert_resolves(venv_resolution, VENV, "venv")


@pytest.mark.parametrize("package,executable,parameter", CONFIGURED_NODES,
                         ids=[f"{p}/{e}" for p, e, _ in CONFIGURED_NODES])
def test_node_without_parameters_stops_with_a_precise_error(package, executable, parameter, venv_resolution,
                                                            ros_env, tmp_path):
    res = venv_resolution["resolved"][f"{package}/{executable}"]
    assert len(res.get("paths", [])) == 1, res
    run_unconfigured(res["paths"][0], parameter, ros_env, tmp_path)


# ---- (c) console entry points ----------------------------------------------------------------

@pytest.mark.parametrize("package,name,target", ALL_ENTRY_POINTS,
                         ids=[f"{p}/{n}" for p, n, _ in ALL_ENTRY_POINTS])
def test_entry_point_imports(package, name, target):
    module_name, _, attr = target.partition(":")
    module = importlib.import_module(module_name)
    assert callable(getattr(module, attr, None)), f"{package} {name}: {target} is not callable"


def test_expected_executables_declared():
    for package, exes in EXECUTABLES.items():
        missing = set(exes) - set(declared_entry_points(package))
        assert not missing, f"src/{package}/setup.py does not declare {sorted(missing)}"


@pytest.mark.parametrize("package", sorted(EXECUTABLES))
def test_installed_entry_points_match_setup_py(package):
    """The venv's (editable) install is not stale: same console scripts as setup.py."""
    dist = importlib.metadata.distribution(package)
    installed = {ep.name: ep.value for ep in dist.entry_points if ep.group == "console_scripts"}
    assert installed == declared_entry_points(package), (
        f"{package}: installed entry points differ from setup.py; re-run scripts/setup.sh")


# ---- (d) launch files ------------------------------------------------------------------------

LAUNCH_FILES = sorted(SRC.glob("*/launch/*.launch.py"))


def launch_nodes(path):
    """(package, executable) of every launch_ros Node(...) in a launch file, checked by ast."""
    tree = ast.parse(path.read_text(), filename=str(path))
    imports = {(n.module, a.name) for n in ast.walk(tree) if isinstance(n, ast.ImportFrom)
               for a in n.names}
    for module, name in [("launch", "LaunchDescription"), ("launch_ros.actions", "Node")]:
        assert (module, name) in imports, f"{path}: no `from {module} import {name}`"
    assert any(isinstance(n, ast.FunctionDef) and n.name == "generate_launch_description"
               for n in tree.body), f"{path}: no top-level generate_launch_description()"
    planned = ("wind_emulator.live", "launch_plan") in imports
    nodes = []
    for call in ast.walk(tree):
        if isinstance(call, ast.Call) and getattr(call.func, "id", None) == "Node":
            kw = {k.arg: k.value for k in call.keywords}
            literal = all(isinstance(kw.get(key), ast.Constant) and isinstance(kw[key].value, str)
                          for key in ("package", "executable"))
            assert literal or planned, (f"{path}:{call.lineno}: Node(package=..., executable=...) must be string "
                                        f"literals or come from wind_emulator.live.launch_plan")
            if literal:
                nodes.append((kw["package"].value, kw["executable"].value))
            else:                      # every process the PLANS below give
                from wind_emulator.live import launch_plan, run_params
                from wind_emulator.scenario import load_scenario
                sc = load_scenario(PARK7)
                for _, kwargs, _ in PLANS.values():
                    nodes += [(pkg, exe) for _, pkg, exe, _ in launch_plan(run_params(sc, **run_params_kwargs(kwargs))[0])]
    return nodes


def test_launch_files_exist():
    names = {p.relative_to(SRC).as_posix() for p in LAUNCH_FILES}
    expected = {"wind_emulator/launch/emulator.launch.py", "grid_bus/launch/grid_bus.launch.py"}
    assert expected <= names, f"missing launch files: {sorted(expected - names)}"


@pytest.mark.parametrize("path", LAUNCH_FILES, ids=[p.name for p in LAUNCH_FILES])
def test_launch_file_names_real_executables(path):
    nodes = launch_nodes(path)
    assert nodes, f"{path}: starts no Node"
    for package, executable in nodes:
        assert package in EXECUTABLES, f"{path}: Node(package={package!r}) is not in src/"
        assert executable in declared_entry_points(package), (
            f"{path}: {package} has no console entry point {executable!r}")
    assert "params_file" in path.read_text(), f"{path}: no params_file launch argument"


def test_emulator_launch_starts_grid_and_park():
    nodes = launch_nodes(SRC / "wind_emulator/launch/emulator.launch.py")
    assert {("grid_bus", "grid_bus"), ("wind_emulator", "emulator"), ("wind_emulator", "park"),
            ("wind_emulator", "recorder")} <= set(nodes)


PARK7 = REPO / "config" / "scenarios" / "park7_fig7.yaml"
PLANS = {  # case -> (`wind-emulator params` options, the same as run_params arguments, the processes in start order)
    "one park, in the grid's process": ([], {}, ["grid_bus"]),
    "one park and the recorder apart": (["--separate-processes", "--record", "BAG"],
                                        dict(placement=dict(composed=False), record_dir="BAG"),
                                        ["recorder", "park", "grid_bus"]),
    # park_1 and the recorder in the grid's process
    "three parks and the recorder": (["--device-processes", "3", "--record", "BAG"],
                                     dict(device_processes=3, record_dir="BAG"), ["park_2", "park_3", "grid_bus"]),
    "a process per device": (["--process-per-device"], dict(process_per_device=True),
                             [f"wt0{k}" for k in range(1, 8)] + ["grid_bus"]),
}


def run_params_kwargs(kwargs, bag_dir="BAG"):
    """A PLANS case's run_params arguments: its placement fields as a Placement, its bag at bag_dir."""
    from wind_emulator.live import Placement
    return {k: bag_dir if k == "record_dir" else Placement(**v) if k == "placement" else v for k, v in kwargs.items()}


def planned_params(tmp_path, options):
    """The parameter file `wind-emulator params PARK7 -o FILE OPTIONS` writes, read back."""
    import argparse
    import yaml
    from wind_emulator.commands import params as params_command
    parser = argparse.ArgumentParser()
    params_command.add_arguments(parser)
    argv = [str(PARK7), "-o", str(tmp_path / "params.yaml")] + [str(tmp_path / o) if o == "BAG" else o for o in options]
    assert params_command.run(parser.parse_args(argv)) == 0
    return yaml.safe_load((tmp_path / "params.yaml").read_text())


@pytest.mark.parametrize("case", list(PLANS))
def test_the_launch_plan_is_what_run_starts(tmp_path, case):
    """emulator.launch.py starts launch_plan(its params file): for the file `wind-emulator params`
    writes (the mapping `run` writes and starts from, run_params), real executables with the
    remappings `run` gives them."""
    from wind_emulator.live import launch_plan, run_params
    from wind_emulator.scenario import load_scenario
    options, kwargs, processes = PLANS[case]
    plan = launch_plan(planned_params(tmp_path, options))
    assert [name for name, *_ in plan] == processes
    for name, package, executable, extra in plan:
        assert executable in declared_entry_points(package)
        if executable == "park":
            assert extra == ([] if name == "park" else ["-r", f"park:__node:={name}"])
        if executable == "turbine":
            assert extra == ["-r", f"__node:={name}"]
        if name == "grid_bus":          # the grid with the first park (composed) unless every process is apart
            assert (package, executable) == (("grid_bus", "grid_bus") if "--separate-processes" in options or
                                             "--process-per-device" in options else ("wind_emulator", "emulator"))
    kwargs = run_params_kwargs(kwargs, tmp_path / "BAG")
    run_mapping, _ = run_params(load_scenario(PARK7), **kwargs)
    assert launch_plan(run_mapping) == plan


# ---- (b) colcon build ------------------------------------------------------------------------

COLCON = VENV / "bin" / "colcon"
COLCON_PACKAGES = ["wind_emulator_interfaces", "grid_bus", "wind_emulator"]


def tree_listing(root):
    return sorted(p.relative_to(root).as_posix() for p in root.rglob("*"))


@pytest.mark.skipif(not COLCON.exists() and os.environ.get("WIND_EMULATOR_ALLOW_NO_COLCON") == "1",
                    reason="colcon is missing and WIND_EMULATOR_ALLOW_NO_COLCON=1")
def test_colcon_build(tmp_path, ros_env, record_property):
    """colcon builds the three packages from a copy of src/ into tmp_path, and `ros2 run`
    resolves (and runs) the executables from that install. About 65 s here."""
    assert COLCON.exists(), (f"{COLCON} is missing: run scripts/setup.sh (or set "
                             "WIND_EMULATOR_ALLOW_NO_COLCON=1 to skip this test locally)")
    src = tmp_path / "src"
    shutil.copytree(SRC, src, ignore=shutil.ignore_patterns(
        "*.egg-info", "__pycache__", "build", "install", "log"))
    before = tree_listing(src)
    install = tmp_path / "install"
    env = dict(ros_env, PATH=f"{VENV / 'bin'}{os.pathsep}{ros_env.get('PATH', '')}",
               CMAKE_PREFIX_PATH=str(VENV), AMENT_PREFIX_PATH=str(VENV),
               COLCON_HOME=str(tmp_path / "colcon_home"))
    cmd = [str(COLCON), "--log-base", str(tmp_path / "log"), "build",
           "--base-paths", str(src), "--build-base", str(tmp_path / "build"),
           "--install-base", str(install), "--merge-install",
           "--event-handlers", "console_cohesion+", "desktop_notification-",
           "--cmake-args", "-DBUILD_TESTING=OFF", f"-DPython3_EXECUTABLE={sys.executable}"]
    start = time.monotonic()
    proc = run_bounded(cmd, env=env, cwd=tmp_path, timeout_s=COLCON_TIMEOUT_S)
    elapsed_s = time.monotonic() - start
    record_property("colcon_build_s", round(elapsed_s, 1))
    print(f"colcon build of {COLCON_PACKAGES}: {elapsed_s:.1f} s")
    output = proc.stdout + proc.stderr
    assert proc.returncode == 0, f"colcon build failed ({elapsed_s:.0f} s):\n{output[-6000:]}"
    for pkg in COLCON_PACKAGES:
        assert f"Finished <<< {pkg}" in output, f"colcon did not build {pkg}:\n{output[-3000:]}"
    assert tree_listing(src) == before, "colcon wrote into the source tree"

    # The index and data files setup.py promises.
    index = install / "share/ament_index/resource_index/packages"
    for pkg in COLCON_PACKAGES:
        assert (index / pkg).is_file(), f"no ament index entry for {pkg}"
        assert (install / "share" / pkg / "package.xml").is_file()
    for launch in LAUNCH_FILES:
        pkg = launch.relative_to(SRC).parts[0]
        assert (install / "share" / pkg / "launch" / launch.name).is_file(), launch.name

    # `ros2 run` against the colcon install first, the venv (ROS itself) after it.
    run_env = dict(ros_env, AMENT_PREFIX_PATH=f"{install}{os.pathsep}{VENV}",
                   PYTHONPATH=str(install / PY_SITE),
                   LD_LIBRARY_PATH=os.pathsep.join(
                       p for p in (str(install / "lib"), ros_env.get("LD_LIBRARY_PATH")) if p))
    answer = resolve(COLCON_PACKAGES + [f"{pkg}/{exe}" for pkg, exes in EXECUTABLES.items()
                                        for exe in exes], run_env)
    assert_resolves(answer, install, "colcon install")

    # The install's own Python code and interfaces are the ones imported, and they work.
    probe = ("import grid_bus.node, wind_emulator.nodes.turbine;"
             "import wind_emulator_interfaces.msg as m;"
             "m.StepCommand(step=3);"
             "print(grid_bus.node.__file__, wind_emulator.nodes.turbine.__file__, m.__file__)")
    proc = run_bounded([sys.executable, "-c", probe], env=run_env, timeout_s=RESOLVE_TIMEOUT_S)
    assert proc.returncode == 0, proc.stderr
    for path in proc.stdout.split():
        assert Path(path).resolve().is_relative_to(install.resolve()), (
            f"imported {path}, not from the colcon install {install}")
    for package, executable, parameter in CONFIGURED_NODES:
        if executable in ("turbine", "grid_bus"):
            path = answer["resolved"][f"{package}/{executable}"]["paths"][0]
            run_unconfigured(path, parameter, run_env, tmp_path)

    # The shipped data is in share/, and a recorded live run starts from the install by scenario
    # name (the overlay of README: install first, the venv after it; kernels compiled once, as
    # scripts/setup.sh does for the venv).
    shipped = install / "share" / "wind_emulator" / "config"
    for kind in ("scenarios", "networks", "turbines", "generators"):
        assert sorted(f.name for f in (shipped / kind).iterdir()) == \
            sorted(f.name for f in (REPO / "config" / kind).iterdir() if f.is_file()), kind
    cli = install / "lib" / "wind_emulator" / "wind-emulator"
    proc = run_bounded([sys.executable, "-m", "wind_emulator.warm_kernels", str(shipped)], env=run_env,
                       cwd=tmp_path, timeout_s=COLCON_TIMEOUT_S)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    proc = run_bounded([sys.executable, str(cli), "run", "example1_short", "--real-time-factor", "0",
                        "--record", str(tmp_path / "bag"), "--run-dir", str(tmp_path / "run")],
                       env=run_env, cwd=tmp_path, timeout_s=COLCON_TIMEOUT_S)
    out = proc.stdout + proc.stderr
    assert proc.returncode == 0, out
    assert "finished 480 steps" in out and "recorded: 481 of 481 steps" in out, out
    params = (tmp_path / "run" / "params.yaml").read_text()
    assert "network_file: package://wind_emulator/config/networks/infinite_bus.yaml" in params   # the installed data,
    assert str(REPO) not in params                                              # named for any machine with the install
