"""The USB half of `fixray ports`: fixray-capable USB devices, or why none can be listed."""

from __future__ import annotations


def usb_rows(backend=None):
    """(rows, None), or ([], reason) when USB is unavailable (pyusb or libusb missing)."""
    if backend is None:
        from .backend import load

        backend, why_not = load()
        if backend is None:
            return [], why_not
    import usb.core

    from .select import Spec, describe, matches

    try:
        return [describe(dev, fn) for dev, fn in matches(Spec(), backend)], None
    except usb.core.USBError as exc:  # e.g. no usbfs in a container: say so, list serial
        return [], f"USB enumeration failed: {exc}"
