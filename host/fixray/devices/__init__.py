"""Devices: every one is opened by name or pyserial URL (registry.py), built on first use
(build.py) and started and stopped by its launcher (sim, qemu, simavr, rp2040js, usb)."""

from .registry import KINDS, NAMED, Link, open_link

__all__ = ["KINDS", "NAMED", "Link", "open_link"]
