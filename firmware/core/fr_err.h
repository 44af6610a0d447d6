/* fr_err.h - the one error enum. Negative, errno-style, so a return value is
 * either a count or size (>= 0) or a reason (< 0). The host maps each code to
 * a message (host/fixray/protocol.py), and ERROR frames carry it. */
#ifndef FR_ERR_H
#define FR_ERR_H

enum fr_err {
    FR_OK          = 0,
    FR_ERR_IO      = -5,   /* port read or write failed */
    FR_ERR_NOMEM   = -12,  /* scene exceeds a compiled limit */
    FR_ERR_BUSY    = -16,  /* request not valid in this state */
    FR_ERR_INVAL   = -22,  /* malformed message or field */
    FR_ERR_RANGE   = -34,  /* value outside the profile's range */
    FR_ERR_NOSCENE = -61,  /* render requested without a complete scene */
    FR_ERR_PROTO   = -71,  /* unknown message type or bad framing */
    FR_ERR_CRC     = -74,  /* frame failed its CRC */
    FR_ERR_TOOBIG  = -90,  /* frame longer than the receive buffer */
    FR_ERR_NOTSUP  = -95   /* scene needs a feature not compiled in */
};

#endif
