"""USB without an OS serial driver: pyusb on the libusb-1.0 that the libusb-package wheel bundles.

    backend.py       load libusb (guarded: pyusb or the library may be missing) and say why not
    select.py        parse usb / usb:VID:PID[:SERIAL], find matching devices and their interface
    transport.py     UsbPort: a pyserial-compatible port over CDC-ACM or vendor bulk endpoints
    connect.py       turn a --device name into an open UsbPort (starting the simulator for usb-sim)
    simdescriptors.py, simbackend.py
                     a simulated USB device at pyusb's IBackend, CDC-ACM descriptors and all,
                     whose bulk endpoints carry bytes to and from the real simulated firmware

Nothing outside this package imports pyusb, so fixray works (serial only) without it.
"""
