/* fr_wire.h - message types and field layouts of protocol v2. The one
 * specification is docs/protocol.md; golden vectors in tests/vectors/ are
 * checked against this code and against host/fixray/protocol.py. */
#ifndef FR_WIRE_H
#define FR_WIRE_H
#include <stdint.h>

#define FR_PROTO_VERSION 2

/* host -> device */
#define FR_MSG_HELLO_REQ     0x01
#define FR_MSG_SCENE_HEADER  0x10
#define FR_MSG_SCENE_SPHERES 0x11
#define FR_MSG_RENDER        0x20
#define FR_MSG_CREDIT        0x21
/* device -> host */
#define FR_MSG_HELLO         0x80
#define FR_MSG_ACK           0x81
#define FR_MSG_LINE          0x82
#define FR_MSG_DONE          0x83
#define FR_MSG_ERROR         0xEE

/* pixel formats (HELLO bitmask and RENDER byte) */
#define FR_PIX_RGB888 1
#define FR_PIX_RGB565 2

/* line compression (RENDER byte; HELLO bitmask of what is besides NONE) */
#define FR_COMP_NONE 0
#define FR_COMP_RLE  1

/* RENDER body: row0 count format compress window, then an optional row mask */
#define FR_RENDER_FIXED 7

/* number profiles: HELLO's profile byte is FR_PROFILE, one of FR_NUM_FX64,
 * FR_NUM_FX32 (named fx32-F: F fraction bits), FR_NUM_F32 (fr_config.h) */

/* payload = type(1) seq(1) body crc32(4, little-endian, over type..body) */
#define FR_FRAME_OVERHEAD 6

#define FR_SCENE_HEADER_FIXED 33  /* bytes before the lights */
#define FR_LIGHT_BYTES 12
#define FR_SPHERE_BYTES 33

static inline uint16_t fr_get_u16(const uint8_t *p)
{
    return (uint16_t)(p[0] | ((uint16_t)p[1] << 8));
}
static inline uint32_t fr_get_u32(const uint8_t *p)
{
    return (uint32_t)p[0] | ((uint32_t)p[1] << 8) | ((uint32_t)p[2] << 16) |
           ((uint32_t)p[3] << 24);
}
/* two's complement without implementation-defined conversion */
static inline int32_t fr_get_i32(const uint8_t *p)
{
    uint32_t u = fr_get_u32(p);
    return u <= 0x7FFFFFFFu ? (int32_t)u : -(int32_t)(~u) - 1;
}
static inline void fr_put_u16(uint8_t *p, uint16_t v)
{
    p[0] = (uint8_t)v;
    p[1] = (uint8_t)(v >> 8);
}
static inline void fr_put_u32(uint8_t *p, uint32_t v)
{
    p[0] = (uint8_t)v;
    p[1] = (uint8_t)(v >> 8);
    p[2] = (uint8_t)(v >> 16);
    p[3] = (uint8_t)(v >> 24);
}

#endif
