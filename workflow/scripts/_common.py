"""Helpers for workflow scripts: logging to snakemake.log."""

import logging
import sys


def setup_logging(snakemake):
    """Send log records and stderr progress lines to the rule's log file."""
    log = snakemake.log[0] if snakemake.log else None
    handlers = [logging.FileHandler(log, mode="w")] if log else [logging.StreamHandler()]
    logging.basicConfig(level=logging.INFO, format="%(asctime)s %(message)s", handlers=handlers, force=True)
    if log:
        sys.stderr = open(log, "a", buffering=1)
    return logging.getLogger("fishbeam")
