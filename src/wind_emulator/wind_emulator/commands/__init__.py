"""Subcommands of the wind-emulator CLI, one module each."""
import pathlib
import sys

from grid_bus.schema import ConfigError


def shipped_config_dir() -> pathlib.Path | None:
    """The package's own data (scenarios, networks, turbines, generators): share/wind_emulator/config
    of an install (colcon, ros2 run), else the source tree's config/ (an editable install); None if
    neither is there."""
    from ament_index_python.packages import PackageNotFoundError, get_package_share_directory
    try:
        share = pathlib.Path(get_package_share_directory("wind_emulator")) / "config"
    except (PackageNotFoundError, ValueError):
        share = None
    source = pathlib.Path(__file__).resolve().parents[2] / "config"
    return next((d for d in (share, source) if d is not None and (d / "scenarios").is_dir()), None)


def scenario_path(argument) -> pathlib.Path:
    """A scenario argument as a file: the path itself when it exists, else, for a bare name such
    as `example1_infinite_bus`, that scenario of the shipped data (shipped_config_dir)."""
    path = pathlib.Path(argument)
    if path.exists() or len(path.parts) != 1:
        return path
    shipped = shipped_config_dir()
    candidate = shipped / "scenarios" / (path.name if path.suffix else f"{path.name}.yaml") if shipped else None
    return candidate if candidate is not None and candidate.is_file() else path


def load_scenario_or_report(path, command: str):
    """The loaded scenario (a file, or the name of a shipped one: scenario_path), or None after
    printing the precise error (the caller exits 2)."""
    from wind_emulator.scenario import load_scenario
    resolved = scenario_path(path)
    try:
        return load_scenario(resolved)
    except ConfigError as err:
        hint = ""
        shipped = shipped_config_dir()
        if not resolved.exists() and len(resolved.parts) == 1 and shipped is not None:
            names = sorted(f.stem for f in (shipped / "scenarios").glob("*.yaml"))
            hint = f"; nor a shipped scenario of that name ({len(names)} in {shipped / 'scenarios'}: {', '.join(names[:6])}, ...)"
        print(f"wind-emulator {command}: {err}{hint}", file=sys.stderr)
        return None


def load_checked_scenario(args, command: str, check):
    """load_scenario_or_report(args.scenario), then check(args, scenario) -> '' or the first bad
    option; None after printing what is wrong (the caller exits 2)."""
    sc = load_scenario_or_report(args.scenario, command)
    error = check(args, sc) if sc is not None else ""
    if error:
        print(f"wind-emulator {command}: {error}", file=sys.stderr)
    return None if sc is None or error else sc
