"""Loading the libusb-1.0 backend, or saying in one line why USB is unavailable.

pyusb and libusb-package are dependencies, but a broken install, a platform without a
bundled wheel, or a stripped-down environment must cost only USB, not serial: every import
here is guarded, and `load()` returns the reason instead of raising.
"""

from __future__ import annotations

from functools import lru_cache


@lru_cache(maxsize=None)
def load():
    """(backend, None) with libusb usable, else (None, reason)."""
    try:
        import usb.backend.libusb1 as libusb1
    except ImportError as exc:
        return None, f"pyusb is not installed ({exc})"
    try:
        import libusb_package
        find_library = libusb_package.find_library
    except ImportError:
        find_library = None  # pyusb then looks for a system libusb-1.0
    be = libusb1.get_backend(find_library=find_library)
    if be is None:
        where = "libusb-package's bundled library" if find_library else "a system libusb-1.0"
        return None, f"libusb-1.0 could not be loaded (tried {where})"
    return be, None
