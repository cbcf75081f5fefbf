"""``python -m services.observer --plant plants/lab.yaml --log runs/x`` runs the observer alone."""

from __future__ import annotations

import argparse
import logging
import signal
import sys
import threading

from services.observer import build_observer_service
from shopfloor.bus.config import BusConfig
from shopfloor.bus.keys import Keys
from shopfloor.plant.loader import PlantError, load_plant


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m services.observer", description=__doc__)
    ap.add_argument("--plant", required=True, help="plant YAML file")
    ap.add_argument("--log", default=None, help="run directory or events.jsonl (default: memory only)")
    ap.add_argument("--listen", action="append", default=[], help="Zenoh endpoint, e.g. tcp/127.0.0.1:7447")
    ap.add_argument("--connect", action="append", default=[], help="Zenoh endpoint to connect to")
    ap.add_argument("--mode", default="peer", choices=["peer", "client", "router"])
    ap.add_argument("--durability", default="flush", choices=["fsync", "flush"])
    args = ap.parse_args(argv)
    logging.basicConfig(level=logging.WARNING, format="%(levelname)s %(name)s: %(message)s")
    try:
        loaded = load_plant(args.plant, check_files=False)
    except PlantError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 1
    stop = threading.Event()
    signal.signal(signal.SIGTERM, lambda *_: stop.set())
    signal.signal(signal.SIGINT, lambda *_: stop.set())
    cfg = BusConfig(mode=args.mode, listen=args.listen, connect=args.connect)
    with cfg.open() as session:
        service = build_observer_service(loaded, session, Keys(loaded.plant.name), args.log, durability=args.durability)
        with service:
            print("ready", flush=True)
            stop.wait()
        for e in service.errors:
            print(e, file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
