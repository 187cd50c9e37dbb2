"""One fact for the scripts that read a run folder's frames over a window of time (the floor
analyses: floor_by_tip_velocity.py, floor_friction_law.py): their common arguments, the run
folders and the window, by default the first 12-s cycle after the 0.3-s landing."""
import argparse


def parser(doc):
    """An ArgumentParser described by the first line of `doc`, with RUN ... and --from-s/--to-s."""
    ap = argparse.ArgumentParser(description=doc.splitlines()[0])
    ap.add_argument("runs", nargs="+")
    ap.add_argument("--from-s", type=float, default=0.3)
    ap.add_argument("--to-s", type=float, default=12.3)
    return ap
