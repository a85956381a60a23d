"""`wind-emulator replay DIR [--rate X] [--clock] [--topics ...]`: republishes a bag onto its
topics with the recorded timing, scaled (like `ros2 bag play`; docs/architecture.md section 5).

Runs the player node (wind_emulator.nodes.player, also `ros2 run wind_emulator player`) in this
process, on the ROS domain of the environment (ROS_DOMAIN_ID; if unset, the lowest domain no live
run or replay of this host holds, printed), which it holds so that no live run starts on it while
the replay publishes (wind_emulator.domain). Each topic is published with the
recorded type and QoS, raw CDR as recorded, in the order recorded; ends after the last message
(or on Ctrl-C) with a line saying what was published and the rate achieved.
"""
from pathlib import Path

PROG = "wind-emulator replay"


def add_arguments(parser) -> None:
    parser.add_argument("bag_dir", metavar="DIR", type=Path, help="bag directory")
    parser.add_argument("--rate", type=float, default=1.0, metavar="X",
                        help="bag seconds per wall second (default 1; 0 = as fast as possible)")
    parser.add_argument("--clock", action="store_true",
                        help="publish /clock with the sim time of the replayed messages (their "
                             "stamps), instead of replaying the bag's own /clock")
    parser.add_argument("--topics", nargs="+", metavar="TOPIC",
                        help="replay only these topics (default: every topic of the bag)")
    parser.add_argument("--wait-for-subscribers", type=int, default=0, metavar="N",
                        help="start when every replayed topic has N subscriptions (default 0: start once the "
                             "subscriptions already on the domain are matched, a wait of at most a few seconds)")
    parser.add_argument("--wait-timeout", type=float, default=30.0, metavar="S",
                        help="bound of --wait-for-subscribers [s] (default 30)")
    parser.add_argument("--delay", type=float, default=0.0, metavar="S",
                        help="wait this long before the first message [s] (default 0)")


def run(args) -> int:
    import sys
    from rclpy.parameter import Parameter
    from wind_emulator.nodes.player import run_player
    if not args.rate >= 0 or not args.delay >= 0 or not args.wait_timeout >= 0 \
            or args.wait_for_subscribers < 0:
        print(f"{PROG}: error: --rate, --delay, --wait-timeout and --wait-for-subscribers must "
              f"be >= 0", file=sys.stderr)
        return 2
    import os
    from wind_emulator import domain
    try:
        claim = domain.claim(f"wind-emulator replay {args.bag_dir}", domain.requested_domain(None))
    except (ValueError, domain.DomainInUse) as err:
        print(f"{PROG}: error: {err}; set ROS_DOMAIN_ID to a free domain (or unset it to let replay choose one)",
              file=sys.stderr)
        return 2
    os.environ["ROS_DOMAIN_ID"] = str(claim.domain_id)
    print(f"replaying on ROS domain {claim.domain_id} (join it with ROS_DOMAIN_ID={claim.domain_id})", flush=True)
    overrides = [
        Parameter("bag_dir", value=str(args.bag_dir)),
        Parameter("rate", value=float(args.rate)),
        Parameter("clock", value=bool(args.clock)),
        Parameter("topics", value=list(args.topics or [""])),
        Parameter("wait_for_subscribers", value=int(args.wait_for_subscribers)),
        Parameter("wait_timeout_s", value=float(args.wait_timeout)),
        Parameter("start_delay_s", value=float(args.delay)),
    ]
    try:
        return run_player(args=["wind-emulator"], parameter_overrides=overrides)
    finally:
        claim.release()
