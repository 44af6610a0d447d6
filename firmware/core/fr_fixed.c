/* fr_fixed.c - wide multiply, integer square roots, normalisation. */
#include "fr_fixed.h"

/* ARMv6-M's assembly below (fr_mul128, fr_rsqrt32, fr_isqrt128, fr_dir3,
 * fr_dir_dot, fr_dir3_dot, fr_pow_q30): each keeps its
 * C form, under a name of its own (_c, _wide), for tests/c/thumb1_tests.c */
#if defined(__ARM_ARCH_6M__) && !defined(FR_NO_ASM)
#define FR_M0_ASM 1
#else
#define FR_M0_ASM 0
#endif

#if defined(__AVR__) && defined(__AVR_HAVE_MUL__)
/* FR_MUL16S's product (fr_fixed.h): r25:r22 = r21:r20 * r19:r18, signed,
 * as in Atmel's AVR201; r26 holds zero while r1 carries products, r1 is
 * cleared on return */
__asm__(".pushsection .text.fr_avr_mulhisi3,\"ax\",@progbits\n"
        ".global fr_avr_mulhisi3\n"
        "fr_avr_mulhisi3:\n"
        "\tclr r26\n"
        "\tmuls r21, r19\n"
        "\tmovw r24, r0\n"
        "\tmul r20, r18\n"
        "\tmovw r22, r0\n"
        "\tmulsu r21, r18\n"
        "\tsbc r25, r26\n"
        "\tadd r23, r0\n"
        "\tadc r24, r1\n"
        "\tadc r25, r26\n"
        "\tmulsu r19, r20\n"
        "\tsbc r25, r26\n"
        "\tadd r23, r0\n"
        "\tadc r24, r1\n"
        "\tadc r25, r26\n"
        "\tclr r1\n"
        "\tret\n"
        ".popsection\n");

/* fr_umul32 and fr_smul32 (fr_fixed.h) in avr-gcc's calling convention: a in
 * r25:r22, b in r21:r18, the product in r25:r18. a moves to r27:r26 and
 * r31:r30; then column k of the product (the MULs a_i b_j with i + j = k) is
 * summed into bytes k, k+1 and k+2, byte k+2 cleared first: every carry has
 * its byte, and nothing overflows. Each byte lives in a register an operand
 * has left (a0 after a0 b3, b0 after a3 b0, ...), so only r28 and r29 (the
 * zero) are saved, where a copy of both operands took five; the bytes are
 * put in order at the end. The signed entry multiplies the magnitudes and
 * negates the product where the signs differ (T): for every int32, as the
 * magnitude of INT32_MIN is 2^31 unsigned. */
#define FR_AVR_MAC3(ai, bj, r0_, r1_, r2_) \
        "\tmul " ai ", " bj "\n\tadd " r0_ ", r0\n\tadc " r1_ ", r1\n\tadc " r2_ ", r29\n"
__asm__(".pushsection .text.fr_avr_umul32,\"ax\",@progbits\n"
        ".global fr_avr_smul32\n"
        ".global fr_avr_umul32\n"
        "fr_avr_smul32:\n"
        "\tmov r26, r25\n"
        "\teor r26, r21\n"
        "\tbst r26, 7\n"           /* T: the signs differ */
        "\tsbrs r25, 7\n"
        "\trjmp 1f\n"
        "\tcom r25\n\tcom r24\n\tcom r23\n\tneg r22\n"
        "\tsbci r23, 0xff\n\tsbci r24, 0xff\n\tsbci r25, 0xff\n"
        "1:\tsbrs r21, 7\n"
        "\trjmp 2f\n"
        "\tcom r21\n\tcom r20\n\tcom r19\n\tneg r18\n"
        "\tsbci r19, 0xff\n\tsbci r20, 0xff\n\tsbci r21, 0xff\n"
        "\trjmp 2f\n"
        "fr_avr_umul32:\n"
        "\tclt\n"
        "2:\tpush r28\n"
        "\tpush r29\n"
        "\tmovw r26, r22\n"        /* a0 a1 */
        "\tmovw r30, r24\n"        /* a2 a3 */
        "\tclr r29\n"
        /* column 0: a0 b0 into p0 p1 (r22 r23) */
        "\tmul r26, r18\n"
        "\tmovw r22, r0\n"
        "\tclr r24\n"              /* p2 */
        /* column 1 into p1 p2 p3 (r25) */
        "\tclr r25\n"
        FR_AVR_MAC3("r26", "r19", "r23", "r24", "r25")
        FR_AVR_MAC3("r27", "r18", "r23", "r24", "r25")
        /* column 2 into p2 p3 p4 (r28) */
        "\tclr r28\n"
        FR_AVR_MAC3("r26", "r20", "r24", "r25", "r28")
        FR_AVR_MAC3("r27", "r19", "r24", "r25", "r28")
        FR_AVR_MAC3("r30", "r18", "r24", "r25", "r28")
        /* column 3 into p3 p4 p5 (r26, once a0 b3 has read a0) */
        "\tmul r26, r21\n"
        "\tclr r26\n"              /* EOR leaves the carry alone */
        "\tadd r25, r0\n\tadc r28, r1\n\tadc r26, r29\n"
        FR_AVR_MAC3("r27", "r20", "r25", "r28", "r26")
        FR_AVR_MAC3("r30", "r19", "r25", "r28", "r26")
        FR_AVR_MAC3("r31", "r18", "r25", "r28", "r26")
        /* column 4 into p4 p5 p6 (r18: b0 is done) */
        "\tclr r18\n"
        FR_AVR_MAC3("r27", "r21", "r28", "r26", "r18")
        FR_AVR_MAC3("r30", "r20", "r28", "r26", "r18")
        FR_AVR_MAC3("r31", "r19", "r28", "r26", "r18")
        /* column 5 into p5 p6 p7 (r19: b1 is done) */
        "\tclr r19\n"
        FR_AVR_MAC3("r30", "r21", "r26", "r18", "r19")
        FR_AVR_MAC3("r31", "r20", "r26", "r18", "r19")
        /* column 6: a3 b3 (no carry leaves byte 7) */
        "\tmul r31, r21\n"
        "\tadd r18, r0\n\tadc r19, r1\n"
        /* p0..p7 = r22 r23 r24 r25 r28 r26 r18 r19 into r18..r25 */
        "\tmovw r20, r24\n"
        "\tmovw r24, r18\n"
        "\tmovw r18, r22\n"
        "\tmov r22, r28\n"
        "\tmov r23, r26\n"
        "\tbrtc 3f\n"
        "\tcom r25\n\tcom r24\n\tcom r23\n\tcom r22\n\tcom r21\n\tcom r20\n\tcom r19\n\tneg r18\n"
        "\tsbci r19, 0xff\n\tsbci r20, 0xff\n\tsbci r21, 0xff\n\tsbci r22, 0xff\n"
        "\tsbci r23, 0xff\n\tsbci r24, 0xff\n\tsbci r25, 0xff\n"
        "3:\tclr r1\n"
        "\tpop r29\n"
        "\tpop r28\n"
        "\tret\n"
        ".popsection\n");
#endif

#if defined(__AVR__) && defined(__AVR_HAVE_MUL__)
/* fx64's fk_seg_misses (fr_num_fx64.h) on the AVR, step by step as its C:
 * cr = the sphere's centre[3] and radius (Q.12), light[3], and gv = the
 * segment's v[3], vv and slack (in that order in fk_seg). u = C - L (its
 * magnitudes in r2..r13, signs in r16), top = max |u| (r25:r22), k = the bits
 * of top >> 14 (r17), rho = ((R + (top >> 8) + slack) >> k) + 1 (r25:r24);
 * u >> k by magnitude with its sign, x = the cross product with v by MULS
 * (AVR201's signed 16x16), |x| >> 14 squared and summed (r13:r10); then
 * xx > ((rho^2 vv) >> 28) by fr_avr_umul32. r14 holds zero. avr-gcc's form
 * took a full register save, six shift calls and six called products with
 * their moves. The same answer: tests/c/avr_arith_tests.c compares the two on
 * the chip. */
#define FR_AVR_SM_U(c)   /* r21:r18 = centre[c] - light[c], Y = cr, X = light */ \
        "\tldd r18, Y+" #c "*4+0\n\tld r0, X+\n\tsub r18, r0\n"               \
        "\tldd r19, Y+" #c "*4+1\n\tld r0, X+\n\tsbc r19, r0\n"               \
        "\tldd r20, Y+" #c "*4+2\n\tld r0, X+\n\tsbc r20, r0\n"               \
        "\tldd r21, Y+" #c "*4+3\n\tld r0, X+\n\tsbc r21, r0\n"               \
        "\tbst r21, 7\n\tbld r16, " #c "\n"                                   \
        "\tbrtc 1f\n"                                                          \
        "\tcom r21\n\tcom r20\n\tcom r19\n\tneg r18\n"                        \
        "\tsbci r19, 0xff\n\tsbci r20, 0xff\n\tsbci r21, 0xff\n"              \
        "1:\n"
#define FR_AVR_SM_MAX(c)   /* top = max(top, r21:r18) */                     \
        "\tcp r22, r18\n\tcpc r23, r19\n\tcpc r24, r20\n\tcpc r25, r21\n"     \
        "\tbrsh 1f\n\tmovw r22, r18\n\tmovw r24, r20\n1:\n"
#define FR_AVR_SM_SIGN(c, lo, hi, m0, m1)   /* lo:hi = +-(m1:m0) */          \
        "\tmov " lo ", " m0 "\n\tmov " hi ", " m1 "\n"                         \
        "\tsbrs r16, " #c "\n\trjmp 1f\n"                                      \
        "\tcom " hi "\n\tneg " lo "\n\tsbci " hi ", 0xff\n1:\n"
/* p3:p0 = a1:a0 * b1:b0 signed (AVR201), a and b in r16..r23 */
#define FR_AVR_SM_MULS(a0, a1, b0, b1, p0, p1, p2, p3)                       \
        "\tmuls " a1 ", " b1 "\n\tmovw " p2 ", r0\n"                           \
        "\tmul " a0 ", " b0 "\n\tmovw " p0 ", r0\n"                            \
        "\tmulsu " a1 ", " b0 "\n\tsbc " p3 ", r14\n"                          \
        "\tadd " p1 ", r0\n\tadc " p2 ", r1\n\tadc " p3 ", r14\n"              \
        "\tmulsu " b1 ", " a0 "\n\tsbc " p3 ", r14\n"                          \
        "\tadd " p1 ", r0\n\tadc " p2 ", r1\n\tadc " p3 ", r14\n"
/* one component of x (fr_avr_sm_x below): v_i, v_j into r17:r16, r23:r22 */
#define FR_AVR_SM_X(i, j)                                                    \
        "\tldd r16, Z+2*" #i "\n\tldd r17, Z+2*" #i "+1\n"                     \
        "\tldd r22, Z+2*" #j "\n\tldd r23, Z+2*" #j "+1\n"                     \
        "\trcall fr_avr_sm_x\n"
/* the next pair (u_a, u_b): (u1, u2), (u2, u0), (u0, u1) as A, B, C rotate */
#define FR_AVR_SM_ROT "\tmovw r22, r18\n\tmovw r18, r20\n\tmovw r20, r26\n\tmovw r26, r22\n"
__asm__(".pushsection .text.fr_avr_seg_misses,\"ax\",@progbits\n"
        ".global fr_avr_seg_misses\n"
        "fr_avr_seg_misses:\n"
        "\tpush r2\n\tpush r3\n\tpush r4\n\tpush r5\n\tpush r6\n\tpush r7\n"
        "\tpush r8\n\tpush r9\n\tpush r10\n\tpush r11\n\tpush r12\n\tpush r13\n"
        "\tpush r14\n\tpush r16\n\tpush r17\n\tpush r28\n\tpush r29\n"
        "\tmovw r28, r24\n"        /* Y = cr */
        "\tmovw r26, r22\n"        /* X = light */
        "\tmovw r30, r20\n"        /* Z = gv */
        "\tclr r14\n"
        "\tclr r16\n"
        /* vv = 0: no filter */
        "\tldd r18, Z+6\n\tldd r19, Z+7\n\tldd r20, Z+8\n\tldd r21, Z+9\n"
        "\tor r18, r19\n\tor r18, r20\n\tor r18, r21\n"
        "\tbrne 2f\n"
        "\trjmp 9f\n"
        "2:\n"
        FR_AVR_SM_U(0)
        "\tmovw r2, r18\n\tmovw r4, r20\n"
        "\tmovw r22, r18\n\tmovw r24, r20\n"
        FR_AVR_SM_U(1)
        "\tmovw r6, r18\n\tmovw r8, r20\n"
        FR_AVR_SM_MAX(1)
        FR_AVR_SM_U(2)
        "\tmovw r10, r18\n\tmovw r12, r20\n"
        FR_AVR_SM_MAX(2)
        /* top = 0: the light at the centre */
        "\tmov r0, r22\n\tor r0, r23\n\tor r0, r24\n\tor r0, r25\n"
        "\tbrne 2f\n"
        "\trjmp 9f\n"
        /* S = R + (top >> 8) + slack in r21:r18 */
        "2:\tldd r18, Y+12\n\tldd r19, Y+13\n\tldd r20, Y+14\n\tldd r21, Y+15\n"
        "\tadd r18, r23\n\tadc r19, r24\n\tadc r20, r25\n\tadc r21, r14\n"
        "\tldd r0, Z+10\n\tadd r18, r0\n\tldd r0, Z+11\n\tadc r19, r0\n"
        "\tldd r0, Z+12\n\tadc r20, r0\n\tldd r0, Z+13\n\tadc r21, r0\n"
        /* k = the bits of top >> 14 = (top >> 8) << 2 >> 8 */
        "\tlsl r23\n\trol r24\n\trol r25\n\tlsl r23\n\trol r24\n\trol r25\n"
        "\tclr r17\n"
        "3:\tmov r0, r24\n\tor r0, r25\n\tbreq 4f\n"
        "\tinc r17\n\tlsr r25\n\tror r24\n\trjmp 3b\n"
        /* S >> k and the magnitudes >> k, k times a bit */
        "4:\tmov r22, r17\n"
        "5:\ttst r22\n\tbreq 6f\n"
        "\tlsr r21\n\tror r20\n\tror r19\n\tror r18\n"
        "\tlsr r5\n\tror r4\n\tror r3\n\tror r2\n"
        "\tlsr r9\n\tror r8\n\tror r7\n\tror r6\n"
        "\tlsr r13\n\tror r12\n\tror r11\n\tror r10\n"
        "\tdec r22\n\trjmp 5b\n"
        /* rho = S + 1, 2^15 or more: the sphere as big as its distance */
        "6:\tsubi r18, 0xff\n\tsbci r19, 0xff\n\tsbci r20, 0xff\n\tsbci r21, 0xff\n"
        "\tor r20, r21\n"
        "\tbreq 7f\n"
        "\trjmp 9f\n"
        "7:\tsbrc r19, 7\n"
        "\trjmp 9f\n"
        "\tmovw r24, r18\n"        /* rho */
        /* u0, u1, u2 with their signs in r19:r18, r21:r20, r23:r22 */
        FR_AVR_SM_SIGN(0, "r26", "r27", "r2", "r3")    /* C = u0 */
        FR_AVR_SM_SIGN(1, "r18", "r19", "r6", "r7")    /* A = u1 */
        FR_AVR_SM_SIGN(2, "r20", "r21", "r10", "r11")  /* B = u2 */
        "\tclr r10\n\tclr r11\n\tclr r12\n\tclr r13\n"
        FR_AVR_SM_X(2, 1)          /* x0 = u1 v2 - u2 v1 */
        FR_AVR_SM_ROT
        FR_AVR_SM_X(0, 2)          /* x1 = u2 v0 - u0 v2 */
        FR_AVR_SM_ROT
        FR_AVR_SM_X(1, 0)          /* x2 = u0 v1 - u1 v0 */
        /* rho^2 in r25:r22, vv in r21:r18, p = their product */
        "\tmul r24, r24\n\tmovw r18, r0\n"
        "\tmul r25, r25\n\tmovw r20, r0\n"
        "\tmul r24, r25\n"
        "\tadd r19, r0\n\tadc r20, r1\n\tadc r21, r14\n"
        "\tadd r19, r0\n\tadc r20, r1\n\tadc r21, r14\n"
        "\tmovw r22, r18\n\tmovw r24, r20\n"
        "\tldd r18, Z+6\n\tldd r19, Z+7\n\tldd r20, Z+8\n\tldd r21, Z+9\n"
        "\tcall fr_avr_umul32\n"
        /* bits 28..59 of p: its bytes 3..7 >> 4, in r24:r21 */
        "\tlsr r25\n\tror r24\n\tror r23\n\tror r22\n\tror r21\n"
        "\tlsr r25\n\tror r24\n\tror r23\n\tror r22\n\tror r21\n"
        "\tlsr r25\n\tror r24\n\tror r23\n\tror r22\n\tror r21\n"
        "\tlsr r25\n\tror r24\n\tror r23\n\tror r22\n\tror r21\n"
        "\tcp r21, r10\n\tcpc r22, r11\n\tcpc r23, r12\n\tcpc r24, r13\n"
        "\tldi r24, 0\n"
        "\tadc r24, r24\n"        /* xx > that */
        "\trjmp 10f\n"
        "9:\tldi r24, 0\n"
        "10:\tclr r1\n"
        "\tpop r29\n\tpop r28\n\tpop r17\n\tpop r16\n\tpop r14\n"
        "\tpop r13\n\tpop r12\n\tpop r11\n\tpop r10\n\tpop r9\n\tpop r8\n"
        "\tpop r7\n\tpop r6\n\tpop r5\n\tpop r4\n\tpop r3\n\tpop r2\n"
        "\tret\n"
        /* xx += (|A v_i - B v_j| >> 14)^2, A = r19:r18, B = r21:r20 */
        "fr_avr_sm_x:\n"
        FR_AVR_SM_MULS("r18", "r19", "r16", "r17", "r2", "r3", "r4", "r5")
        FR_AVR_SM_MULS("r20", "r21", "r22", "r23", "r6", "r7", "r8", "r9")
        "\tsub r2, r6\n\tsbc r3, r7\n\tsbc r4, r8\n\tsbc r5, r9\n"
        "\tsbrs r5, 7\n\trjmp 1f\n"
        "\tcom r5\n\tcom r4\n\tcom r3\n\tcom r2\n\tsec\n"
        "\tadc r2, r14\n\tadc r3, r14\n\tadc r4, r14\n\tadc r5, r14\n"
        "1:\tlsl r3\n\trol r4\n\trol r5\n\tlsl r3\n\trol r4\n\trol r5\n"
        "\tmul r4, r4\n\tadd r10, r0\n\tadc r11, r1\n\tadc r12, r14\n\tadc r13, r14\n"
        "\tmul r5, r5\n\tadd r12, r0\n\tadc r13, r1\n"
        "\tmul r4, r5\n"
        "\tadd r11, r0\n\tadc r12, r1\n\tadc r13, r14\n"
        "\tadd r11, r0\n\tadc r12, r1\n\tadc r13, r14\n"
        "\tret\n"
        ".popsection\n");
#endif

#if defined(__AVR__)
/* r25:r18 += 1, as assembler text: SUBI/SBCI of -1 carry the borrow's complement up */
#define FR_AVR_INC64 "\tsubi r18, 0xff\n\tsbci r19, 0xff\n\tsbci r20, 0xff\n\tsbci r21, 0xff\n" \
                     "\tsbci r22, 0xff\n\tsbci r23, 0xff\n\tsbci r24, 0xff\n\tsbci r25, 0xff\n"
/* one bit of an arithmetic shift right of r25:r18 */
#define FR_AVR_ASR64_1 "\tasr r25\n\tror r24\n\tror r23\n\tror r22\n\tror r21\n\tror r20\n\tror r19\n\tror r18\n"
/* fr_asr, fr_rsr_up and fr_shl (fr_fixed.h): x in r25:r18 and s in r16, the
 * result in r25:r18. An arithmetic shift right is the floor of x / 2^s, as
 * the C's magnitudes give, and fr_rsr_up is ((x >> (s-1)) + 1) >> 1, the
 * same floor of (x + 2^(s-1)) / 2^s; r27 holds x's sign byte for the fill. */
__asm__(".pushsection .text.fr_avr_shift64,\"ax\",@progbits\n"
        ".global fr_rsr_up\n"
        ".global fr_asr\n"
        ".global fr_shl\n"
        "fr_rsr_up:\n"
        "\tmov r26, r16\n"
        "\tdec r26\n"
        "\trcall 10f\n"
        FR_AVR_INC64
        FR_AVR_ASR64_1
        "\tret\n"
        "fr_asr:\n"
        "\tmov r26, r16\n"
        "10:\tmov r27, r25\n"
        "\tlsl r27\n"
        "\tsbc r27, r27\n"         /* 0 or 0xff */
        "\tsbrs r26, 5\n"
        "\trjmp 1f\n"
        "\tmovw r18, r22\n"        /* >> 32 */
        "\tmovw r20, r24\n"
        "\tmov r22, r27\n"
        "\tmov r23, r27\n"
        "\tmovw r24, r22\n"
        "1:\tsbrs r26, 4\n"
        "\trjmp 2f\n"
        "\tmovw r18, r20\n"        /* >> 16 */
        "\tmovw r20, r22\n"
        "\tmovw r22, r24\n"
        "\tmov r24, r27\n"
        "\tmov r25, r27\n"
        "2:\tsbrs r26, 3\n"
        "\trjmp 3f\n"
        "\tmov r18, r19\n"         /* >> 8 */
        "\tmov r19, r20\n"
        "\tmov r20, r21\n"
        "\tmov r21, r22\n"
        "\tmov r22, r23\n"
        "\tmov r23, r24\n"
        "\tmov r24, r25\n"
        "\tmov r25, r27\n"
        "3:\tandi r26, 7\n"
        "\tbreq 5f\n"
        "4:" FR_AVR_ASR64_1
        "\tdec r26\n"
        "\tbrne 4b\n"
        "5:\tret\n"
        "fr_shl:\n"
        "\tmov r26, r16\n"
        "\tsbrs r26, 5\n"
        "\trjmp 1f\n"
        "\tmovw r22, r18\n"        /* << 32 */
        "\tmovw r24, r20\n"
        "\tclr r18\n"
        "\tclr r19\n"
        "\tmovw r20, r18\n"
        "1:\tsbrs r26, 4\n"
        "\trjmp 2f\n"
        "\tmovw r24, r22\n"        /* << 16 */
        "\tmovw r22, r20\n"
        "\tmovw r20, r18\n"
        "\tclr r18\n"
        "\tclr r19\n"
        "2:\tsbrs r26, 3\n"
        "\trjmp 3f\n"
        "\tmov r25, r24\n"         /* << 8 */
        "\tmov r24, r23\n"
        "\tmov r23, r22\n"
        "\tmov r22, r21\n"
        "\tmov r21, r20\n"
        "\tmov r20, r19\n"
        "\tmov r19, r18\n"
        "\tclr r18\n"
        "3:\tandi r26, 7\n"
        "\tbreq 5f\n"
        "4:\tlsl r18\n"
        "\trol r19\n"
        "\trol r20\n"
        "\trol r21\n"
        "\trol r22\n"
        "\trol r23\n"
        "\trol r24\n"
        "\trol r25\n"
        "\tdec r26\n"
        "\tbrne 4b\n"
        "5:\tret\n"
        ".popsection\n");
#endif

#if defined(__AVR__)
/* one bit of the shifts below, as assembler text: 32 bits (r25:r22), 40 bits
 * (r25:r21, r21 the byte that left) and fr_u64_rsr_up's 48 (r23:r18) */
#define FR_AVR_SHR32_1 "\tlsr r25\n\tror r24\n\tror r23\n\tror r22\n"
#define FR_AVR_SHL32_1 "\tlsl r22\n\trol r23\n\trol r24\n\trol r25\n"
#define FR_AVR_SHL40_1 "\tlsl r21\n\trol r22\n\trol r23\n\trol r24\n\trol r25\n"
#define FR_AVR_SHR40_1 "\tlsr r21\n\tror r25\n\tror r24\n\tror r23\n\tror r22\n"
#define FR_AVR_SHR48_1 "\tlsr r23\n\tror r22\n\tror r21\n\tror r20\n\tror r19\n\tror r18\n"

/* fr_u64_rsr_up and fr_top32 in registers, x in r25:r18 and s (e) in r16, the
 * result in r25:r22: whole bytes by moves, then unrolled groups of 4, 2 and 1
 * single-bit shifts of the bytes the result needs, where the C took two or three calls of
 * fr_shr32_v/fr_shl32_v and a prologue (a third of uno4's cycles at fx64). The
 * same integers: (x + 2^(s-1)) >> s = ((x >> (s-1)) + 1) >> 1, of which only
 * bits 0..32 of x >> (s-1) matter, and bits 32..63 of x << e. */
__asm__(".pushsection .text.fr_u64_rsr_up,\"ax\",@progbits\n"
        ".global fr_u64_rsr_up\n"
        "fr_u64_rsr_up:\n"
        "\tmov r26, r16\n"
        "\tdec r26\n"              /* r = s - 1 in 0..31 */
        "\tsbrs r26, 4\n"
        "\trjmp 1f\n"
        "\tmovw r18, r20\n"        /* >> 16: bytes 0..6 kept */
        "\tmovw r20, r22\n"
        "\tmovw r22, r24\n"
        "\tclr r24\n"
        "1:\tsbrs r26, 3\n"
        "\trjmp 2f\n"
        "\tmov r18, r19\n"         /* >> 8: bytes 0..5 kept */
        "\tmov r19, r20\n"
        "\tmov r20, r21\n"
        "\tmov r21, r22\n"
        "\tmov r22, r23\n"
        "\tmov r23, r24\n"
        "2:\tsbrs r26, 2\n"
        "\trjmp 7f\n"
        FR_AVR_SHR48_1 FR_AVR_SHR48_1 FR_AVR_SHR48_1 FR_AVR_SHR48_1
        "7:\tsbrs r26, 1\n"
        "\trjmp 8f\n"
        FR_AVR_SHR48_1 FR_AVR_SHR48_1
        "8:\tsbrs r26, 0\n"
        "\trjmp 4f\n"
        FR_AVR_SHR48_1
        "4:\tsubi r18, 0xff\n"     /* + 1 (carry clear only if r18 wrapped to 0) */
        "\tsbci r19, 0xff\n"
        "\tsbci r20, 0xff\n"
        "\tsbci r21, 0xff\n"
        "\tsbci r22, 0xff\n"
        "\tlsr r22\n"              /* >> 1: bits 1..32 */
        "\tror r21\n"
        "\tror r20\n"
        "\tror r19\n"
        "\tror r18\n"
        "\tmovw r24, r20\n"
        "\tmovw r22, r18\n"
        "\tret\n"
        ".popsection\n"
        ".pushsection .text.fr_top32,\"ax\",@progbits\n"
        ".global fr_top32\n"
        "fr_top32:\n"
        "\tmov r26, r16\n"
        "\tsbrs r26, 5\n"
        "\trjmp 1f\n"
        "\tmovw r22, r18\n"        /* << 32 */
        "\tmovw r24, r20\n"
        "\tclr r18\n"
        "\tclr r19\n"
        "\tclr r20\n"
        "\tclr r21\n"
        "1:\tsbrs r26, 4\n"
        "\trjmp 2f\n"
        "\tmovw r24, r22\n"        /* << 16 */
        "\tmovw r22, r20\n"
        "\tmovw r20, r18\n"
        "2:\tsbrs r26, 3\n"
        "\trjmp 3f\n"
        "\tmov r25, r24\n"         /* << 8: bytes 3..7 kept */
        "\tmov r24, r23\n"
        "\tmov r23, r22\n"
        "\tmov r22, r21\n"
        "\tmov r21, r20\n"
        "3:\tsbrs r26, 2\n"
        "\trjmp 7f\n"
        FR_AVR_SHL40_1 FR_AVR_SHL40_1 FR_AVR_SHL40_1 FR_AVR_SHL40_1
        "7:\tsbrs r26, 1\n"
        "\trjmp 8f\n"
        FR_AVR_SHL40_1 FR_AVR_SHL40_1
        "8:\tsbrs r26, 0\n"
        "\trjmp 5f\n"
        FR_AVR_SHL40_1
        "5:\tret\n"
        ".popsection\n");

/* fr_shr32_v, fr_shl32_v and fr_avr_cut32 (fr_fixed.h): after the whole
 * bytes, 1 to 4 bits as unrolled groups of 4, 2, 1, and 5 to 7 as one byte
 * more and 3 to 1 bits back, through the byte that left (r21) */
__asm__(".pushsection .text.fr_avr_shift32,\"ax\",@progbits\n"
        ".global fr_shr32_v\n"
        ".global fr_shl32_v\n"
        ".global fr_avr_cut32\n"
        "fr_avr_cut32:\n"
        "\tsbrs r25, 7\n"
        "\trjmp fr_shr32_v\n"
        "\tcom r25\n"             /* x = -x */
        "\tcom r24\n"
        "\tcom r23\n"
        "\tneg r22\n"
        "\tsbci r23, 0xff\n"
        "\tsbci r24, 0xff\n"
        "\tsbci r25, 0xff\n"
        "\trcall fr_shr32_v\n"
        "\tcom r25\n"
        "\tcom r24\n"
        "\tcom r23\n"
        "\tneg r22\n"
        "\tsbci r23, 0xff\n"
        "\tsbci r24, 0xff\n"
        "\tsbci r25, 0xff\n"
        "\tret\n"
        "fr_shr32_v:\n"
        "\tsbrs r20, 4\n"
        "\trjmp 1f\n"
        "\tmovw r22, r24\n"
        "\tclr r24\n"
        "\tclr r25\n"
        "1:\tsbrs r20, 3\n"
        "\trjmp 2f\n"
        "\tmov r22, r23\n"
        "\tmov r23, r24\n"
        "\tmov r24, r25\n"
        "\tclr r25\n"
        "2:\tandi r20, 7\n"
        "\tcpi r20, 5\n"
        "\tbrsh 5f\n"
        "\tsbrs r20, 2\n"
        "\trjmp 3f\n"
        FR_AVR_SHR32_1 FR_AVR_SHR32_1 FR_AVR_SHR32_1 FR_AVR_SHR32_1
        "3:\tsbrs r20, 1\n"
        "\trjmp 4f\n"
        FR_AVR_SHR32_1 FR_AVR_SHR32_1
        "4:\tsbrs r20, 0\n"
        "\tret\n"
        FR_AVR_SHR32_1
        "\tret\n"
        "5:\tmov r21, r22\n"      /* 5 to 7 bits: a byte more, 8 - b back */
        "\tmov r22, r23\n"
        "\tmov r23, r24\n"
        "\tmov r24, r25\n"
        "\tclr r25\n"
        "\tsubi r20, 8\n"
        "\tneg r20\n"
        "\tsbrs r20, 1\n"
        "\trjmp 6f\n"
        FR_AVR_SHL40_1 FR_AVR_SHL40_1
        "6:\tsbrs r20, 0\n"
        "\tret\n"
        FR_AVR_SHL40_1
        "\tret\n"
        "fr_shl32_v:\n"
        "\tsbrs r20, 4\n"
        "\trjmp 1f\n"
        "\tmovw r24, r22\n"
        "\tclr r22\n"
        "\tclr r23\n"
        "1:\tsbrs r20, 3\n"
        "\trjmp 2f\n"
        "\tmov r25, r24\n"
        "\tmov r24, r23\n"
        "\tmov r23, r22\n"
        "\tclr r22\n"
        "2:\tandi r20, 7\n"
        "\tcpi r20, 5\n"
        "\tbrsh 5f\n"
        "\tsbrs r20, 2\n"
        "\trjmp 3f\n"
        FR_AVR_SHL32_1 FR_AVR_SHL32_1 FR_AVR_SHL32_1 FR_AVR_SHL32_1
        "3:\tsbrs r20, 1\n"
        "\trjmp 4f\n"
        FR_AVR_SHL32_1 FR_AVR_SHL32_1
        "4:\tsbrs r20, 0\n"
        "\tret\n"
        FR_AVR_SHL32_1
        "\tret\n"
        "5:\tmov r21, r25\n"      /* the same, the other way */
        "\tmov r25, r24\n"
        "\tmov r24, r23\n"
        "\tmov r23, r22\n"
        "\tclr r22\n"
        "\tsubi r20, 8\n"
        "\tneg r20\n"
        "\tsbrs r20, 1\n"
        "\trjmp 6f\n"
        FR_AVR_SHR40_1 FR_AVR_SHR40_1
        "6:\tsbrs r20, 0\n"
        "\tret\n"
        FR_AVR_SHR40_1
        "\tret\n"
        ".popsection\n");

/* fr_clz64 (fr_fixed.h) for x != 0 in r25:r18: 8 for each zero byte from the
 * top, then a bit at a time in the first non-zero one (the C spilled x and
 * called __clzsi2 and __clzhi2) */
__asm__(".pushsection .text.fr_clz64,\"ax\",@progbits\n"
        ".global fr_clz64\n"
        "fr_clz64:\n"
        "\tclr r26\n"
        "\tmov r27, r25\n"
        "\ttst r27\n"
        "\tbrne 1f\n"
        "\tldi r26, 8\n"
        "\tor r27, r24\n"
        "\tbrne 1f\n"
        "\tldi r26, 16\n"
        "\tor r27, r23\n"
        "\tbrne 1f\n"
        "\tldi r26, 24\n"
        "\tor r27, r22\n"
        "\tbrne 1f\n"
        "\tldi r26, 32\n"
        "\tor r27, r21\n"
        "\tbrne 1f\n"
        "\tldi r26, 40\n"
        "\tor r27, r20\n"
        "\tbrne 1f\n"
        "\tldi r26, 48\n"
        "\tor r27, r19\n"
        "\tbrne 1f\n"
        "\tldi r26, 56\n"
        "\tor r27, r18\n"
        "\trjmp 1f\n"
        "2:\tinc r26\n"
        "1:\tlsl r27\n"
        "\tbrcc 2b\n"
        "\tmov r24, r26\n"
        "\tclr r25\n"
        "\tret\n"
        ".popsection\n");
#endif

/* leading zeros of an 8-bit value (8 for 0), for fr_clz32_table */
const uint8_t fr_clz8[256] = {
    8, 7, 6, 6, 5, 5, 5, 5, 4, 4, 4, 4, 4, 4, 4, 4,
    3, 3, 3, 3, 3, 3, 3, 3, 3, 3, 3, 3, 3, 3, 3, 3,
    2, 2, 2, 2, 2, 2, 2, 2, 2, 2, 2, 2, 2, 2, 2, 2,
    2, 2, 2, 2, 2, 2, 2, 2, 2, 2, 2, 2, 2, 2, 2, 2,
    1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1,
    1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1,
    1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1,
    1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1,
    0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0,
    0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0,
    0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0,
    0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0,
    0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0,
    0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0,
    0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0,
    0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0,
};

/* FR_CLZ32 on ARMv6-M (fr_util.h); built everywhere, so the host tests check it */
unsigned fr_clz32_table(uint32_t x)
{
    return fr_clz32_by_table(x);
}

#if defined(__AVR__)
/* |x| in registers (x in r25:r18): the sign bit tested, the complement plus
 * one, where avr-gcc calls a 64-bit comparison and negation */
__asm__(".pushsection .text.fr_avr_mag64,\"ax\",@progbits\n"
        "fr_avr_mag64:\n"
        "\tsbrs r25, 7\n"
        "\tret\n"
        "\tcom r18\n"
        "\tcom r19\n"
        "\tcom r20\n"
        "\tcom r21\n"
        "\tcom r22\n"
        "\tcom r23\n"
        "\tcom r24\n"
        "\tcom r25\n"
        FR_AVR_INC64
        "\tret\n"
        ".popsection\n");
uint64_t fr_avr_mag64(int64_t x);
#define mag64(x) fr_avr_mag64(x)
#else
static uint64_t mag64(int64_t x)
{
    return x < 0 ? (uint64_t)0 - (uint64_t)x : (uint64_t)x;
}
#endif

#if defined(__AVR__) && defined(__AVR_HAVE_MUL__)
/* r[0..15] += a[0..7] * b[0..7] modulo 2^128, unsigned, little-endian bytes,
 * by rows: for each non-zero byte a_i, r[i + j] += a_i b_j + carry for
 * j = 0..7 (at most 255 * 255 + 2 * 255: a carry byte), then the carry runs
 * up through r[i + 8..15]. A zero byte of a (most operands are far below
 * 2^63) skips its row. A fraction of the flash the C below costs on avr-gcc
 * (a library call per 64-bit add and shift; the sizes are in the commit
 * log), and no slower; adding in place needs no product on the stack. Y and r15/r16 are the caller's:
 * saved. */
__asm__(".pushsection .text.fr_avr_mac64,\"ax\",@progbits\n"
        ".global fr_avr_mac64\n"
        "fr_avr_mac64:\n"           /* r24:r25 = r, r22:r23 = a, r20:r21 = b */
        "\tpush r15\n"
        "\tpush r16\n"
        "\tpush r28\n"
        "\tpush r29\n"
        "\tclr r15\n"
        "\tmovw r26, r22\n"          /* X = a */
        "\tldi r19, 8\n"             /* rows left: 8 - i */
        "2:\tld r18, X+\n"           /* a_i */
        "\ttst r18\n"
        "\tbreq 4f\n"
        "\tmovw r28, r20\n"          /* Y = b */
        "\tmovw r30, r24\n"          /* Z = r + i */
        "\tldi r23, 8\n"
        "\tclr r22\n"                /* the carry */
        "3:\tld r16, Y+\n"
        "\tmul r18, r16\n"
        "\tld r16, Z\n"
        "\tadd r0, r16\n"
        "\tadc r1, r15\n"
        "\tadd r0, r22\n"
        "\tadc r1, r15\n"
        "\tst Z+, r0\n"
        "\tmov r22, r1\n"
        "\tdec r23\n"
        "\tbrne 3b\n"
        "\tmov r23, r19\n"           /* r[i + 8..15]: 8 - i bytes */
        "\tld r16, Z\n"
        "\tadd r16, r22\n"
        "\tst Z+, r16\n"
        "\trjmp 6f\n"
        "5:\tld r16, Z\n"            /* LD, ST, DEC, RJMP leave the carry alone */
        "\tadc r16, r15\n"
        "\tst Z+, r16\n"
        "6:\tdec r23\n"
        "\tbrne 5b\n"
        "4:\tadiw r24, 1\n"
        "\tdec r19\n"
        "\tbrne 2b\n"
        "\tclr r1\n"
        "\tpop r29\n"
        "\tpop r28\n"
        "\tpop r16\n"
        "\tpop r15\n"
        "\tret\n"
        ".popsection\n");
void fr_avr_mac64(fr_i128 *r, const uint64_t *a, const uint64_t *b);

/* fr_i128's sums as 16-byte loops on memory, x in r25:r24 and y in r23:r22:
 * DEC leaves the carry alone, so one ADC (SBC) chain runs through them */
#define FR_AVR_SUM128(name, op)   /* x op= y, op an ADC or SBC */            \
        name ":\n"                                                           \
        "\tmovw r26, r24\n"                                                  \
        "\tmovw r30, r22\n"                                                  \
        "\tldi r18, 16\n"                                                    \
        "\tclc\n"                                                            \
        "1:\tld r19, X\n"                                                    \
        "\tld r20, Z+\n"                                                     \
        "\t" op " r19, r20\n"                                                \
        "\tst X+, r19\n"                                                     \
        "\tdec r18\n"                                                        \
        "\tbrne 1b\n"                                                        \
        "\tret\n"
__asm__(".pushsection .text.fr_avr_i128,\"ax\",@progbits\n"
        ".global fr_avr_add128\n"   /* fr_i128_add_to (fr_fixed.h) */
        FR_AVR_SUM128("fr_avr_add128", "adc")
        FR_AVR_SUM128("fr_avr_sub128", "sbc")
        "fr_avr_neg128:\n"          /* x = -x */
        "\tmovw r26, r24\n"
        "\tldi r18, 16\n"
        "\tclc\n"
        "1:\tld r19, X\n"
        "\tldi r20, 0\n"
        "\tsbc r20, r19\n"
        "\tst X+, r20\n"
        "\tdec r18\n"
        "\tbrne 1b\n"
        "\tret\n"
        ".popsection\n");
void fr_avr_add128(fr_i128 *x, const fr_i128 *y);
void fr_avr_sub128(fr_i128 *x, const fr_i128 *y);
void fr_avr_neg128(fr_i128 *x);

fr_i128 fr_i128_add(fr_i128 a, fr_i128 b)
{
    fr_avr_add128(&a, &b);
    return a;
}

fr_i128 fr_i128_sub(fr_i128 a, fr_i128 b)
{
    fr_avr_sub128(&a, &b);
    return a;
}

fr_i128 fr_i128_neg(fr_i128 a)
{
    fr_avr_neg128(&a);
    return a;
}

/* r -= a b modulo 2^128 for |a|, |b| < 2^63: the magnitudes' product is
 * added where a b < 0, and else r - |a b| = -(-r + |a b|) */
static void msub128(fr_i128 *r, int64_t a, int64_t b)
{
    uint64_t u[2];
    bool pos;
    u[0] = (uint64_t)a;
    u[1] = (uint64_t)b;
    /* the signs from the bytes in memory: avr-gcc shifts by 63 in a library loop */
    pos = FR_NEG64_AT(&u[0]) == FR_NEG64_AT(&u[1]);
    u[0] = mag64(a);
    u[1] = mag64(b);
    if (pos) fr_avr_neg128(r);
    fr_avr_mac64(r, &u[0], &u[1]);
    if (pos) fr_avr_neg128(r);
}

void fr_i128_mac(fr_i128 *r, int64_t a, int64_t b)
{
    msub128(r, -a, b);
}

fr_i128 fr_mul128(int64_t a, int64_t b)
{
    fr_i128 r;
    memset(&r, 0, sizeof r);
    msub128(&r, -a, b);
    return r;
}

fr_i128 fr_mul128_sub(int64_t b1, int64_t b2, int64_t a, int64_t c)
{
    fr_i128 r;
    memset(&r, 0, sizeof r);
    msub128(&r, a, c);
    msub128(&r, -b1, b2);
    return r;
}

#else
#if FR_M0_ASM
/* fr_mul128 in Thumb-1 (the C below is fr_mul128_c, which
 * tests/c/thumb1_tests.c compares with it and with libgcc's 64-bit products
 * on the chip): the magnitudes and the result's sign as masks, the four
 * 32x32 products of fr_umul32_asm from copies of the magnitudes on the
 * stack, summed in columns in registers, and the sign applied to the four
 * words as (w ^ m) - m before one STM. AAPCS: the result by the address in
 * r0, a in r3:r2, b on the stack. (Counts against GCC's: the commit messages.) */
__asm__(".pushsection .text.fr_mul128,\"ax\",%progbits\n"
        ".syntax unified\n"
        ".thumb\n"
        /* (r3:r0) = r0 r1, unsigned; r1, r2, r4 clobbered */
        ".macro FR_M0_UMUL\n"
        "\tlsrs r2, r0, #16\n"
        "\tlsrs r3, r1, #16\n"
        "\tuxth r0, r0\n"
        "\tuxth r1, r1\n"
        "\tmovs r4, r0\n"
        "\tmuls r4, r3\n"
        "\tmuls r3, r2\n"
        "\tmuls r2, r1\n"
        "\tmuls r0, r1\n"
        "\tadds r4, r4, r2\n"
        "\tbcc 61f\n"
        "\tmovs r1, #1\n"
        "\tlsls r1, r1, #16\n"
        "\tadds r3, r3, r1\n"
        "61:\tlsls r2, r4, #16\n"
        "\tlsrs r4, r4, #16\n"
        "\tadds r0, r0, r2\n"
        "\tadcs r3, r4\n"
        ".endm\n"
        ".global fr_mul128\n"
        ".type fr_mul128, %function\n"
        ".thumb_func\n"
        "fr_mul128:\n"
        "\tpush {r4, r5, r6, r7, lr}\n"
        "\tldr r4, [sp, #20]\n"                 /* b's words */
        "\tldr r5, [sp, #24]\n"
        "\tmovs r1, r3\n"
        "\teors r1, r5\n"
        "\tasrs r1, r1, #31\n"                  /* m: the product's sign */
        "\tpush {r0, r1}\n"
        "\tasrs r1, r3, #31\n"                  /* |a| in r3:r2, |b| in r5:r4 */
        "\teors r2, r1\n"
        "\teors r3, r1\n"
        "\tsubs r2, r2, r1\n"
        "\tsbcs r3, r1\n"
        "\tasrs r1, r5, #31\n"
        "\teors r4, r1\n"
        "\teors r5, r1\n"
        "\tsubs r4, r4, r1\n"
        "\tsbcs r5, r1\n"
        "\tpush {r2, r3, r4, r5}\n"             /* a0 a1 b0 b1 at sp 0, 4, 8, 12 */
        /* a0 b0: word 0 in ip, word 1 in r5 */
        "\tmovs r0, r2\n"
        "\tmovs r1, r4\n"
        "\tFR_M0_UMUL\n"
        "\tmov ip, r0\n"
        "\tmovs r5, r3\n"
        /* + a0 b1 at word 1: word 2 in r6 */
        "\tldr r0, [sp]\n"
        "\tldr r1, [sp, #12]\n"
        "\tFR_M0_UMUL\n"
        "\tadds r5, r5, r0\n"
        "\tmovs r6, #0\n"
        "\tadcs r6, r3\n"
        /* + a1 b1 at word 2: word 3 in r7 */
        "\tldr r0, [sp, #4]\n"
        "\tldr r1, [sp, #12]\n"
        "\tFR_M0_UMUL\n"
        "\tadds r6, r6, r0\n"
        "\tmovs r7, #0\n"
        "\tadcs r7, r3\n"
        /* + a1 b0 at word 1 */
        "\tldr r0, [sp, #4]\n"
        "\tldr r1, [sp, #8]\n"
        "\tFR_M0_UMUL\n"
        "\tadds r5, r5, r0\n"
        "\tadcs r6, r3\n"
        "\tmovs r0, #0\n"
        "\tadcs r7, r0\n"
        /* the sign, and the four words */
        "\tadd sp, #16\n"
        "\tpop {r0, r1}\n"
        "\tmov r2, ip\n"
        "\teors r2, r1\n"
        "\teors r5, r1\n"
        "\teors r6, r1\n"
        "\teors r7, r1\n"
        "\tsubs r2, r2, r1\n"
        "\tsbcs r5, r1\n"
        "\tsbcs r6, r1\n"
        "\tsbcs r7, r1\n"
        "\tstmia r0!, {r2, r5, r6, r7}\n"
        "\tpop {r4, r5, r6, r7, pc}\n"
        ".purgem FR_M0_UMUL\n"
        ".size fr_mul128, . - fr_mul128\n"
        ".syntax divided\n"
        ".popsection\n");
fr_i128 fr_mul128_c(int64_t a, int64_t b)
#else
fr_i128 fr_mul128(int64_t a, int64_t b)
#endif
{
    uint64_t ua = mag64(a), ub = mag64(b);
    uint32_t a0 = (uint32_t)ua, a1 = (uint32_t)(ua >> 32);
    uint32_t b0 = (uint32_t)ub, b1 = (uint32_t)(ub >> 32);
    uint64_t p00 = fr_umul32(a0, b0), p01 = fr_umul32(a0, b1);
    uint64_t p10 = fr_umul32(a1, b0), p11 = fr_umul32(a1, b1);
    /* middle column: at most 3 * (2^32-1) summed into 64 bits, no overflow */
    uint64_t mid = (p00 >> 32) + (p01 & 0xffffffffu) + (p10 & 0xffffffffu);
    fr_i128 r;
    r.lo = (p00 & 0xffffffffu) | (mid << 32);
    r.hi = p11 + (p01 >> 32) + (p10 >> 32) + (mid >> 32);
    if ((a < 0) != (b < 0)) r = fr_i128_neg(r);
    return r;
}
#endif

/* 2^15 / sqrt((i + 16) / 64) - 2^15, rounded, i = 0..48: the knots of
 * fr_rsqrt32's seed on [1/4, 1] in steps of 1/64. Between two knots the seed
 * is their chord, which lies above the convex 1/sqrt by less than
 * (1/64)^2 / 8 * f''/f = 2^-14.4 / x^2 relative: 2^-11.4 at x = 1/4. */
#if defined(__AVR__) && defined(__AVR_HAVE_MUL__) && FR_ROM_IS_FLASH
#define FR_AVR_RSQRT 1   /* fr_rsqrt32 in assembly (below), reading the knots with LPM */
#else
#define FR_AVR_RSQRT 0
#endif
#if FR_AVR_RSQRT
__attribute__((used))
#endif
static const uint16_t FR_ROM rsqrt_knot[49] = {
    32768, 30811, 29020, 27372, 25849, 24437, 23121, 21893, 20742, 19661,
    18643, 17682, 16773, 15911, 15093, 14314, 13573, 12865, 12189, 11542,
    10923, 10328, 9757, 9209, 8681, 8172, 7682, 7209, 6752, 6310,
    5883, 5470, 5069, 4681, 4305, 3940, 3585, 3240, 2905, 2579,
    2262, 1954, 1653, 1360, 1075, 796, 524, 259, 0,
};

#if FR_AVR_RSQRT
/* fr_rsqrt32 on the AVR: the C below, step by step in the registers, where
 * avr-gcc's took a full register save, five library products, a 64-bit
 * subtraction and a shift call (~720 cycles; these ~350). The same integers:
 * tests/c/avr_arith_tests.c compares the two on the chip (FR_AVR_REF builds
 * the C as fr_rsqrt32_ref). x in r25:r22, the result in r25:r22; r17 holds
 * zero, y lives in r29:r28 across fr_avr_umul32 (which keeps them). */
__asm__(".pushsection .text.fr_rsqrt32,\"ax\",@progbits\n"
        ".global fr_rsqrt32\n"
        "fr_rsqrt32:\n"
        "\tpush r16\n\tpush r17\n\tpush r28\n\tpush r29\n"
        "\tclr r17\n"
        /* k0, k1 = knots i, i+1, i = (x >> 26) - 16 */
        "\tmov r30, r25\n"
        "\tlsr r30\n"
        "\tandi r30, 0xfe\n"
        "\tldi r31, 0\n"
        "\tsubi r30, lo8(-(rsqrt_knot - 32))\n"
        "\tsbci r31, hi8(-(rsqrt_knot - 32))\n"
        "\tlpm r20, Z+\n\tlpm r21, Z+\n"     /* k0 */
        "\tlpm r26, Z+\n\tlpm r27, Z\n"      /* k1 */
        /* f = (x >> 10) & 0xffff in r19:r18 */
        "\tmov r0, r25\n\tmov r19, r24\n\tmov r18, r23\n"
        "\tlsr r0\n\tror r19\n\tror r18\n"
        "\tlsr r0\n\tror r19\n\tror r18\n"
        /* d = k0 - k1 in r31:r30; t = (d f) >> 16 in r27:r26 (byte 1 in r16) */
        "\tmovw r30, r20\n\tsub r30, r26\n\tsbc r31, r27\n"
        "\tmul r30, r18\n\tmov r16, r1\n\tclr r26\n\tclr r27\n"
        "\tmul r30, r19\n\tadd r16, r0\n\tadc r26, r1\n\tadc r27, r17\n"
        "\tmul r31, r18\n\tadd r16, r0\n\tadc r26, r1\n\tadc r27, r17\n"
        "\tmul r31, r19\n\tadd r26, r0\n\tadc r27, r1\n"
        /* y = 2^15 + k0 - t in r29:r28, 2^16 cut to 2^16 - 1: k0 - t <= 2^15, and
         * adding 2^15 carries (SUBI 0x80 leaves C clear) for 2^15 alone */
        "\tmovw r28, r20\n\tsub r28, r26\n\tsbc r29, r27\n"
        "\tsubi r29, 0x80\n"
        "\tbrcs 1f\n"
        "\tldi r28, 0xff\n\tldi r29, 0xff\n"
        /* y^2 in r21:r18 */
        "1:\tmul r28, r28\n\tmovw r18, r0\n"
        "\tmul r29, r29\n\tmovw r20, r0\n"
        "\tmul r28, r29\n"
        "\tadd r19, r0\n\tadc r20, r1\n\tadc r21, r17\n"
        "\tadd r19, r0\n\tadc r20, r1\n\tadc r21, r17\n"
        /* p = x y^2; rs = the high word of 2^62 - p, in r31:r30:r27:r26: the
         * low word's 0 - lo borrows for lo != 0 */
        "\tcall fr_avr_umul32\n"
        "\tcp r1, r18\n\tcpc r1, r19\n\tcpc r1, r20\n\tcpc r1, r21\n"
        "\tldi r26, 0\n\tldi r27, 0\n\tldi r30, 0\n\tldi r31, 0x40\n"
        "\tsbc r26, r22\n\tsbc r27, r23\n\tsbc r30, r24\n\tsbc r31, r25\n"
        /* u = |rs| < 2^20 in r30:r27:r26, T = rs < 0 */
        "\tbst r31, 7\n"
        "\tbrtc 2f\n"
        "\tcom r31\n\tcom r30\n\tcom r27\n\tneg r26\n"
        "\tsbci r27, 0xff\n\tsbci r30, 0xff\n\tsbci r31, 0xff\n"
        /* c1 = ((y >> 8) u + (((y & 0xff) u) >> 8)) >> 8 in r25:r23 */
        "2:\tmul r28, r26\n\tmov r18, r1\n"
        "\tmul r28, r30\n\tmov r19, r0\n\tmov r20, r1\n"
        "\tmul r28, r27\n\tadd r18, r0\n\tadc r19, r1\n\tadc r20, r17\n"
        "\tmul r29, r26\n\tmovw r22, r0\n"
        "\tmul r29, r30\n\tmovw r24, r0\n"
        "\tmul r29, r27\n\tadd r23, r0\n\tadc r24, r1\n\tadc r25, r17\n"
        "\tadd r22, r18\n\tadc r23, r19\n\tadc r24, r20\n\tadc r25, r17\n"
        /* v = u >> 4 in r27:r26; w = v^2, its high half in r21:r20 */
        "\tlsr r30\n\tror r27\n\tror r26\n"
        "\tlsr r30\n\tror r27\n\tror r26\n"
        "\tlsr r30\n\tror r27\n\tror r26\n"
        "\tlsr r30\n\tror r27\n\tror r26\n"
        "\tmul r26, r26\n\tmov r18, r1\n"
        "\tmul r27, r27\n\tmovw r20, r0\n"
        "\tmul r26, r27\n"
        "\tadd r18, r0\n\tadc r20, r1\n\tadc r21, r17\n"
        "\tadd r18, r0\n\tadc r20, r1\n\tadc r21, r17\n"
        /* q = (w >> 16)(y >> 2) in r31:r30:r27:r26 */
        "\tmovw r18, r28\n"
        "\tlsr r19\n\tror r18\n\tlsr r19\n\tror r18\n"
        "\tmul r20, r18\n\tmovw r26, r0\n"
        "\tmul r21, r19\n\tmovw r30, r0\n"
        "\tmul r20, r19\n\tadd r27, r0\n\tadc r30, r1\n\tadc r31, r17\n"
        "\tmul r21, r18\n\tadd r27, r0\n\tadc r30, r1\n\tadc r31, r17\n"
        /* 3q in r21:r18, c2 = 3q >> 22 in r27:r26 */
        "\tmovw r18, r26\n\tmovw r20, r30\n"
        "\tlsl r18\n\trol r19\n\trol r20\n\trol r21\n"
        "\tadd r18, r26\n\tadc r19, r27\n\tadc r20, r30\n\tadc r21, r31\n"
        "\tclr r27\n"
        "\tlsl r20\n\trol r21\n\trol r27\n"
        "\tlsl r20\n\trol r21\n\trol r27\n"
        "\tmov r26, r21\n"
        /* out = y 2^15 + c2 +- c1 in r21:r18 */
        "\tclr r18\n\tclr r19\n\tmovw r20, r28\n"
        "\tlsr r21\n\tror r20\n\tror r19\n"
        "\tadd r18, r26\n\tadc r19, r27\n\tadc r20, r17\n\tadc r21, r17\n"
        "\tbrts 3f\n"
        "\tadd r18, r23\n\tadc r19, r24\n\tadc r20, r25\n\tadc r21, r17\n"
        "\trjmp 4f\n"
        "3:\tsub r18, r23\n\tsbc r19, r24\n\tsbc r20, r25\n\tsbc r21, r17\n"
        /* at most 2^31 */
        "4:\tcpi r18, 1\n\tcpc r19, r17\n\tcpc r20, r17\n\tldi r26, 0x80\n\tcpc r21, r26\n"
        "\tbrcs 5f\n"
        "\tldi r18, 0\n\tldi r19, 0\n\tldi r20, 0\n\tldi r21, 0x80\n"
        "5:\tmovw r22, r18\n\tmovw r24, r20\n"
        "\tclr r1\n"
        "\tpop r29\n\tpop r28\n\tpop r17\n\tpop r16\n"
        "\tret\n"
        ".popsection\n");
#endif

#if FR_M0_ASM
/* the knots as pairs (2^15 + k_i, k_i - k_{i+1}), i = 0..47, 8 bytes apart:
 * two loads and no sums for fr_rsqrt32's Thumb-1 form below */
__attribute__((used)) static const uint32_t rsqrt_pair[48][2] = {
    {65536, 1957}, {63579, 1791}, {61788, 1648}, {60140, 1523}, {58617, 1412}, {57205, 1316},
    {55889, 1228}, {54661, 1151}, {53510, 1081}, {52429, 1018}, {51411, 961}, {50450, 909},
    {49541, 862}, {48679, 818}, {47861, 779}, {47082, 741}, {46341, 708}, {45633, 676},
    {44957, 647}, {44310, 619}, {43691, 595}, {43096, 571}, {42525, 548}, {41977, 528},
    {41449, 509}, {40940, 490}, {40450, 473}, {39977, 457}, {39520, 442}, {39078, 427},
    {38651, 413}, {38238, 401}, {37837, 388}, {37449, 376}, {37073, 365}, {36708, 355},
    {36353, 345}, {36008, 335}, {35673, 326}, {35347, 317}, {35030, 308}, {34722, 301},
    {34421, 293}, {34128, 285}, {33843, 279}, {33564, 272}, {33292, 265}, {33027, 259},
};

/* fr_rsqrt32 in Thumb-1: the C below (fr_rsqrt32_c, which
 * tests/c/thumb1_tests.c compares with it on the chip) step by step in six
 * registers, fewer instructions than GCC's: the knots from one pair,
 * the cut of 2^16 as y - (y >> 16), rho's borrow from NEGS's carry, the sign
 * as a mask, c1 as floor(y u / 2^16) from u's halves (the C's two roundings
 * by 2^8 are that one: (y >> 8) u is whole) and the cut at 2^31 from
 * out - 1's sign (out > 0); off knot 0, which alone can need the two cuts
 * (K0 < 2^16 and out < 0.98 2^31 beyond it), without them. */
__asm__(".syntax unified\n"
        ".thumb\n"
        /* x in r0 -> fr_rsqrt32(x) in r0 from the knot pair's address in r3; r1-r3
         * and t4, t5 (low registers) clobbered; clamp 0 leaves out the two cuts,
         * which only x < 17 2^26 (knot 0) can need (y = 2^16, out > 2^31) */
        ".macro FR_M0_RSQRT_PAIR t4, t5, clamp\n"
        "\tldr r1, [r3]\n"            /* 2^15 + k0 */
        "\tldr r2, [r3, #4]\n"        /* k0 - k1 */
        "\tlsls r3, r0, #6\n"
        "\tlsrs r3, r3, #16\n"        /* f */
        "\tmuls r2, r3\n"
        "\tlsrs r2, r2, #16\n"
        "\tsubs r1, r1, r2\n"         /* y <= 2^16 */
        ".if \\clamp\n"
        "\tlsrs r2, r1, #16\n"
        "\tsubs r1, r1, r2\n"         /* y < 2^16 */
        ".endif\n"
        "\tmovs r2, r1\n"
        "\tmuls r2, r1\n"             /* Y = y^2 */
        /* p = x Y: its high word in t4, its low word in r0 */
        "\tlsrs r3, r0, #16\n"
        "\tlsrs \\t4, r2, #16\n"
        "\tuxth r0, r0\n"
        "\tuxth r2, r2\n"
        "\tmovs \\t5, r0\n"
        "\tmuls \\t5, \\t4\n"
        "\tmuls \\t4, r3\n"
        "\tmuls r3, r2\n"
        "\tmuls r0, r2\n"
        "\tadds \\t5, \\t5, r3\n"
        "\tbcc 51f\n"
        "\tmovs r2, #1\n"
        "\tlsls r2, r2, #16\n"
        "\tadds \\t4, \\t4, r2\n"
        "51:\tlsls r3, \\t5, #16\n"
        "\tlsrs \\t5, \\t5, #16\n"
        "\tadds r0, r0, r3\n"
        "\tadcs \\t4, \\t5\n"
        /* rs = 2^30 - hi - [lo != 0]: NEGS leaves C = [lo == 0]; 2^30 from the
         * literal pool (one load where MOVS and LSLS are two) */
        "\tldr r2, =0x40000000\n"
        "\tnegs r0, r0\n"
        "\tsbcs r2, \\t4\n"
        "\tasrs r3, r2, #31\n"        /* the sign mask */
        "\teors r2, r3\n"
        "\tsubs r2, r2, r3\n"         /* u = |rs| */
        /* c1 = ((y >> 8) u + (((y & 0xff) u) >> 8)) >> 8 = floor(y u / 2^16)
         * = y (u >> 16) + ((y (u & 0xffff)) >> 16) */
        "\tlsrs r0, r2, #16\n"
        "\tmuls r0, r1\n"
        "\tuxth \\t4, r2\n"
        "\tmuls \\t4, r1\n"
        "\tlsrs \\t4, \\t4, #16\n"
        "\tadds r0, r0, \\t4\n"
        /* c2 = (((u >> 4)^2 >> 16) (y >> 2) 3) >> 22 */
        "\tlsrs r2, r2, #4\n"
        "\tmuls r2, r2\n"
        "\tlsrs r2, r2, #16\n"
        "\tlsrs \\t4, r1, #2\n"
        "\tmuls r2, \\t4\n"
        "\tlsls \\t4, r2, #1\n"
        "\tadds r2, r2, \\t4\n"
        "\tlsrs r2, r2, #22\n"
        /* out = (y << 15) + c2 +- c1, at most 2^31 */
        "\tlsls r1, r1, #15\n"
        "\tadds r1, r1, r2\n"
        "\teors r0, r3\n"
        "\tsubs r0, r0, r3\n"
        "\tadds r0, r0, r1\n"
        ".if \\clamp\n"
        "\tsubs r1, r0, #1\n"
        "\tbpl 52f\n"
        "\tmovs r0, #1\n"
        "\tlsls r0, r0, #31\n"
        "52:\n"
        ".endif\n"
        ".endm\n"
        /* x in r0 -> fr_rsqrt32(x) in r0; r1-r3 and t4, t5 (low registers) clobbered */
        ".macro FR_M0_RSQRT t4, t5\n"
        "\tlsrs r3, r0, #26\n"
        "\tlsls r3, r3, #3\n"
        "\tldr r2, =rsqrt_pair - 128\n"
        "\tadds r3, r3, r2\n"
        "\tFR_M0_RSQRT_PAIR \\t4, \\t5, 1\n"
        ".endm\n"
        /* the same in line: off knot 0 without the cuts, by a branch over knot 0's code */
        ".macro FR_M0_RSQRT_FAST t4, t5\n"
        "\tlsrs r3, r0, #26\n"
        "\tsubs r3, #16\n"
        "\tbne 55f\n"
        "\tFR_M0_RSQRT \\t4, \\t5\n"
        "\tb 56f\n"
        "55:\tlsls r3, r3, #3\n"
        "\tldr r2, =rsqrt_pair\n"
        "\tadds r3, r3, r2\n"
        "\tFR_M0_RSQRT_PAIR \\t4, \\t5, 0\n"
        "56:\n"
        ".endm\n"
        ".syntax divided\n");
__asm__(".pushsection .text.fr_rsqrt32,\"ax\",%progbits\n"
        ".syntax unified\n"
        ".thumb\n"
        ".global fr_rsqrt32\n"
        ".type fr_rsqrt32, %function\n"
        ".thumb_func\n"
        "fr_rsqrt32:\n"
        "\tpush {r4, r5, lr}\n"
        "\tlsrs r3, r0, #26\n"
        "\tsubs r3, #16\n"
        "\tbeq 1f\n"                 /* knot 0: with the cuts */
        "\tlsls r3, r3, #3\n"
        "\tldr r2, =rsqrt_pair\n"
        "\tadds r3, r3, r2\n"
        "\tFR_M0_RSQRT_PAIR r4, r5, 0\n"
        "\tpop {r4, r5, pc}\n"
        "1:\tFR_M0_RSQRT r4, r5\n"
        "\tpop {r4, r5, pc}\n"
        ".ltorg\n"
        ".size fr_rsqrt32, . - fr_rsqrt32\n"
        ".syntax divided\n"
        ".popsection\n");
#define FR_M0_RSQRT 1
#else
#define FR_M0_RSQRT 0
#endif

#if !FR_AVR_RSQRT || defined(FR_AVR_REF)
#if FR_AVR_RSQRT
uint32_t fr_rsqrt32_ref(uint32_t x);
uint32_t fr_rsqrt32_ref(uint32_t x)
#elif FR_M0_RSQRT
uint32_t fr_rsqrt32_c(uint32_t x)
#else
uint32_t fr_rsqrt32(uint32_t x)
#endif
{
    unsigned i = (unsigned)fr_shr32(x, 26) - 16u;
    uint32_t f = fr_shr32(x, 10) & 0xffffu;             /* x's place between knots i and i+1, Q.16 */
#if defined(__AVR__)
    uint32_t k0 = FR_ROM_READ_U16(&rsqrt_knot[i]), k1 = FR_ROM_READ_U16(&rsqrt_knot[i + 1]);
#else
    const uint16_t *kp = &rsqrt_knot[i];                     /* knots i, i+1 from one address */
    uint32_t k0 = FR_ROM_READ_U16(kp), k1 = FR_ROM_READ_U16(kp + 1);
#endif
    uint32_t y = 32768u + k0 - fr_shr32(FR_MUL16U(k0 - k1, f), 16), out, u, c1, c2, w;   /* Q.15; (k0 - k1) f < 2^27 */
    int32_t rs;
    /* the chord's 2^-11.4, the knots' and the step's roundings (2^-16, 2^-15):
     * y = (1 + e) / sqrt(x) with |e| < 2^-11.2; 1/sqrt(1/4) = 2^16 itself is cut
     * to 2^16 - 1 (e = -2^-16) so that y^2 fits 32 bits */
    if (y > 0xffffu) y = 0xffffu;
    /* The step from 1/sqrt(1 - rho) = 1 + rho/2 + 3 rho^2/8 + ..., with
     * rho = 1 - x y^2 (|rho| < 2^-10.2, the omitted 5 rho^3/16 < 2^-32): y^2 is
     * exact in 32 bits, so one wide product gives rho to 2^-30, and the rest
     * are 32-bit products (16x16 where the operands fit: the AVR's MULs). No
     * Newton step, no division. */
    /* rho 2^30 = floor((2^62 - x y^2) / 2^32) = 2^30 - hi - [lo != 0], in words */
    {
        uint64_t p = fr_umul32(x, FR_MUL16U(y, y));
#if defined(__AVR__)   /* the same: the 64-bit difference's high word, signed, in fewer bytes */
        uint32_t hw = fr_hi32(((uint64_t)1 << 62) - p);
        rs = hw >> 31 ? -(int32_t)~hw - 1 : (int32_t)hw;
#else
        rs = (int32_t)(((uint32_t)1 << 30) - fr_top32(p, 0) - ((uint32_t)p != 0u ? 1u : 0u));
#endif
    }
    u = rs < 0 ? (uint32_t)0 - (uint32_t)rs : (uint32_t)rs;                      /* < 2^20 */
    c1 = fr_shr32(fr_shr32(y, 8) * u + fr_shr32((y & 0xffu) * u, 8), 8);   /* y rho/2, Q.30 of the result */
    w = FR_MUL16U(fr_shr32(u, 4), fr_shr32(u, 4));              /* rho^2 2^52, < 2^32 */
    c2 = fr_shr32(FR_MUL16U(fr_shr32(w, 16), fr_shr32(y, 2)) * 3u, 22);   /* y 3 rho^2 / 8; the product < 2^31.6 */
#if defined(__AVR__)   /* y < 2^16: byte moves and one shift, where avr-gcc -Os loops 15 times */
    out = (y << 16 >> 1) + c2;
#else
    out = (y << 15) + c2;
#endif
    out = rs < 0 ? out - c1 : out + c1;
    return out > ((uint32_t)1 << 31) ? (uint32_t)1 << 31 : out;
}
#endif

uint32_t fr_recip_q30(uint32_t d)
{
    uint32_t y = fr_rsqrt32(d), z, w;
    z = fr_u64_bits(fr_umul32(y, y), 30);
    w = fr_hi32(fr_umul32(d, z));                       /* Q.30 of d z (~1) */
    return fr_u64_bits(fr_umul32(z, ((uint32_t)1 << 31) - w), 30);
}

uint32_t fr_ratio_q30(uint64_t num, uint64_t den)
{
    unsigned e = fr_clz64(den);
    uint32_t d = fr_top32(den, e);                      /* [2^31, 2^32) */
    uint32_t n = fr_top32(num, e);                      /* <= d */
    uint32_t t = (uint32_t)(fr_umul32(n, fr_recip_q30(d)) >> 32);
    return t > (uint32_t)FR_UNIT_ONE ? (uint32_t)FR_UNIT_ONE : t;
}

fr_i128 fr_i128_mul_u32(fr_i128 x, uint32_t k)
{
    /* the product modulo 2^128 of the two's-complement pattern is the signed
     * product: words of x times k, carried upwards */
    uint64_t p0 = fr_umul32((uint32_t)x.lo, k), p1 = fr_umul32((uint32_t)(x.lo >> 32), k);
    uint64_t p2 = fr_umul32((uint32_t)x.hi, k), p3 = fr_umul32((uint32_t)(x.hi >> 32), k);
    uint64_t mid = (p0 >> 32) + (p1 & 0xffffffffu);
    fr_i128 r;
    r.lo = (p0 & 0xffffffffu) | (mid << 32);
    r.hi = (mid >> 32) + (p1 >> 32) + p2 + (p3 << 32);
    return r;
}

/* The AVR's deepest stack runs through the square roots (a shadow segment's
 * fr_isqrt128 -> fr_isqrt64 -> fr_rsqrt32): there each step is a function of
 * its own, called last where it can be, so no frame waits on fr_rsqrt32 but
 * the small one that holds x. In line elsewhere: the same integers. */
#if defined(__AVR__)
#define FR_AVR_STEP FR_NOINLINE static
#else
#define FR_AVR_STEP static
#endif

#if defined(__AVR__) && defined(__AVR_HAVE_MUL__) && FR_AVR_RSQRT
/* fr_isqrt64 on the AVR: the C below (kept as fr_isqrt64_ref for avr-arith,
 * FR_AVR_REF) in one frame of pushes, where avr-gcc's two took full register
 * saves and its walk called 64-bit shifts, compares and sums. x in r25:r18
 * (kept in r9:r2), the root in r25:r22 (r13:r10 while it is made); the
 * estimate r = min(p >> s, 2^32 - 1), p = hi y, s = 30 + e/2, from p's top
 * word (s >= 32: fr_shr32_v) or from p << (32 - s) with the bits that leave
 * (s = 30, 31); then the walk on diff = x - r^2 (r9:r2, |diff| < 2^63):
 * up while diff < 0 (diff += 2r - 1, r--), down while diff >= 2r + 1. */
__asm__(".pushsection .text.fr_isqrt64,\"ax\",@progbits\n"
        ".global fr_isqrt64\n"
        "fr_isqrt64:\n"
        "\tpush r2\n\tpush r3\n\tpush r4\n\tpush r5\n\tpush r6\n\tpush r7\n"
        "\tpush r8\n\tpush r9\n\tpush r10\n\tpush r11\n\tpush r12\n\tpush r13\n"
        "\tpush r16\n\tpush r17\n"
        "\tclr r17\n"
        "\tmovw r2, r18\n\tmovw r4, r20\n\tmovw r6, r22\n\tmovw r8, r24\n"
        "\tclr r10\n\tclr r11\n\tmovw r12, r10\n"   /* x = 0: 0 */
        "\tmov r0, r18\n\tor r0, r19\n\tor r0, r20\n\tor r0, r21\n"
        "\tor r0, r22\n\tor r0, r23\n\tor r0, r24\n\tor r0, r25\n"
        "\tbrne 1f\n"
        "\trjmp 9f\n"
        /* e = clz & ~1 (r16), hi = x << e >> 32 (r13:r10), y = fr_rsqrt32(hi) */
        "1:\tcall fr_clz64\n"
        "\tmov r16, r24\n\tandi r16, 0xfe\n"
        "\tmovw r18, r2\n\tmovw r20, r4\n\tmovw r22, r6\n\tmovw r24, r8\n"
        "\tcall fr_top32\n"
        "\tmovw r10, r22\n\tmovw r12, r24\n"
        "\tcall fr_rsqrt32\n"
        /* p = hi y */
        "\tmovw r18, r22\n\tmovw r20, r24\n"
        "\tmovw r22, r10\n\tmovw r24, r12\n"
        "\tcall fr_avr_umul32\n"
        "\tlsr r16\n"            /* e/2 */
        "\tcpi r16, 2\n"
        "\tbrlo 2f\n"
        "\tmov r20, r16\n\tsubi r20, 2\n"   /* s - 32 */
        "\tcall fr_shr32_v\n"
        "\trjmp 4f\n"
        /* s = 30 + e/2 < 32: p << (2 - e/2), the bits out of r25 in r26 */
        "2:\tclr r26\n"
        "\tldi r27, 2\n\tsub r27, r16\n"
        "3:\tlsl r21\n\trol r22\n\trol r23\n\trol r24\n\trol r25\n\trol r26\n"
        "\tdec r27\n\tbrne 3b\n"
        "\ttst r26\n"
        "\tbreq 4f\n"
        "\tldi r22, 0xff\n\tldi r23, 0xff\n\tmovw r24, r22\n"   /* at most 2^32 - 1 */
        /* r, r^2, diff = x - r^2 */
        "4:\tmovw r10, r22\n\tmovw r12, r24\n"
        "\tmovw r18, r22\n\tmovw r20, r24\n"
        "\tcall fr_avr_umul32\n"
        "\tsub r2, r18\n\tsbc r3, r19\n\tsbc r4, r20\n\tsbc r5, r21\n"
        "\tsbc r6, r22\n\tsbc r7, r23\n\tsbc r8, r24\n\tsbc r9, r25\n"
        /* while diff < 0: diff += 2r - 1, r-- */
        "5:\tsbrs r9, 7\n"
        "\trjmp 6f\n"
        "\tmovw r18, r10\n\tmovw r20, r12\n\tclr r22\n"
        "\tlsl r18\n\trol r19\n\trol r20\n\trol r21\n\trol r22\n"
        "\tsubi r18, 1\n\tsbci r19, 0\n\tsbci r20, 0\n\tsbci r21, 0\n\tsbci r22, 0\n"
        "\tadd r2, r18\n\tadc r3, r19\n\tadc r4, r20\n\tadc r5, r21\n"
        "\tadc r6, r22\n\tadc r7, r17\n\tadc r8, r17\n\tadc r9, r17\n"
        "\tldi r18, 1\n"
        "\tsub r10, r18\n\tsbc r11, r17\n\tsbc r12, r17\n\tsbc r13, r17\n"
        "\trjmp 5b\n"
        /* while diff >= 2r + 1: diff -= 2r + 1, r++ */
        "6:\tmovw r18, r10\n\tmovw r20, r12\n\tclr r22\n"
        "\tlsl r18\n\trol r19\n\trol r20\n\trol r21\n\trol r22\n"
        "\tori r18, 1\n"
        "\tcp r2, r18\n\tcpc r3, r19\n\tcpc r4, r20\n\tcpc r5, r21\n"
        "\tcpc r6, r22\n\tcpc r7, r17\n\tcpc r8, r17\n\tcpc r9, r17\n"
        "\tbrlo 9f\n"
        "\tsub r2, r18\n\tsbc r3, r19\n\tsbc r4, r20\n\tsbc r5, r21\n"
        "\tsbc r6, r22\n\tsbc r7, r17\n\tsbc r8, r17\n\tsbc r9, r17\n"
        "\tsec\n"
        "\tadc r10, r17\n\tadc r11, r17\n\tadc r12, r17\n\tadc r13, r17\n"
        "\trjmp 6b\n"
        "9:\tmovw r22, r10\n\tmovw r24, r12\n"
        "\tclr r1\n"
        "\tpop r17\n\tpop r16\n"
        "\tpop r13\n\tpop r12\n\tpop r11\n\tpop r10\n\tpop r9\n\tpop r8\n"
        "\tpop r7\n\tpop r6\n\tpop r5\n\tpop r4\n\tpop r3\n\tpop r2\n"
        "\tret\n"
        ".popsection\n");
#define FR_AVR_ISQRT64 1
#else
#define FR_AVR_ISQRT64 0
#endif

#if !FR_AVR_ISQRT64 || defined(FR_AVR_REF)
#if FR_AVR_ISQRT64
#define fr_isqrt64 fr_isqrt64_ref
uint32_t fr_isqrt64_ref(uint64_t x);
#endif
/* fr_isqrt64 from the estimate y = fr_rsqrt32(hi), hi = x << e in [2^30, 2^32) */
FR_AVR_STEP uint32_t isqrt64_walk(uint64_t x, uint32_t hi, uint32_t y, unsigned e)
{
    unsigned s;
    uint64_t p, r, rr;
    /* within a few units: hi rsqrt(hi) >> (30 + e/2), by word when it can */
    p = fr_umul32(hi, y);
    s = 30u + e / 2;
    r = s >= 32 ? (uint64_t)((uint32_t)(p >> 32) >> (s - 32)) : (s == 30 ? p >> 30 : p >> 31);
    if (r > 0xffffffffu) r = 0xffffffffu;
    rr = fr_umul32((uint32_t)r, (uint32_t)r);
#if FR_THUMB1
    {
        /* the same walk on the remainder x - r^2 (the estimate is within a
         * few units, so |x - r^2| < 2^38), one 64-bit value where two
         * spilled Thumb-1's registers */
        uint32_t r32 = (uint32_t)r;
        int64_t rem = x >= rr ? (int64_t)(x - rr) : -(int64_t)(rr - x);
        while (rem < 0) {
            rem += 2 * (int64_t)r32 - 1;
            r32--;
        }
        while (rem >= 2 * (int64_t)r32 + 1) {
            rem -= 2 * (int64_t)r32 + 1;
            r32++;
        }
        return r32;
    }
#else
    /* walk to the floor: (r+1)^2 - r^2 = 2r + 1 */
    while (rr > x) {
        rr -= 2 * r - 1;
        r--;
    }
    while (x - rr >= 2 * r + 1) {
        rr += 2 * r + 1;
        r++;
    }
    return (uint32_t)r;
#endif
}

uint32_t fr_isqrt64(uint64_t x)
{
    unsigned e;
    uint32_t hi;
    if (x == 0) return 0;
    e = fr_clz64(x) & ~1u;                    /* even: x << e has its root << e/2 */
    hi = fr_top32(x, e);                       /* [2^30, 2^32) */
    return isqrt64_walk(x, hi, fr_rsqrt32(hi), e);
}
#if FR_AVR_ISQRT64
#undef fr_isqrt64
#endif
#endif

/* x / 4^k below 2^62, k in *kp (and x's bits in *bp, off the AVR): the
 * discarded low bits cost < 2^-30 relative */
#if defined(__AVR__)
FR_AVR_STEP uint64_t isqrt128_cut(fr_i128 x, unsigned *kp)
#else
FR_AVR_STEP uint64_t isqrt128_cut(fr_i128 x, unsigned *kp, unsigned *bp)
#endif
{
    unsigned bits, k = 0;
    bits = x.hi ? 128u - fr_clz64(x.hi) : (x.lo ? 64u - fr_clz64(x.lo) : 0u);
    if (bits > 62) {
#if defined(__AVR__)
        /* there the words cost more flash than the library's shifts */
        k = (bits - 61) / 2;                     /* 2k in [2, 64] */
        x.lo = 2 * k < 64 ? (x.lo >> (2 * k)) | (x.hi << (64 - 2 * k)) : x.hi >> (2 * k - 64);
#else
        /* x >> 2k by 32-bit words: a 64-bit shift by a variable count is a
         * call on the M0 */
        uint32_t w0 = (uint32_t)x.lo, w1 = (uint32_t)(x.lo >> 32), w2 = (uint32_t)x.hi,
                 w3 = (uint32_t)(x.hi >> 32);
        unsigned q, r;
        k = (bits - 61) / 2;                     /* 2k in [2, 64] */
        q = (2 * k) / 32;                        /* whole words */
        r = (2 * k) % 32;
        if (q == 1) { w0 = w1; w1 = w2; w2 = w3; }
        else if (q == 2) { w0 = w2; w1 = w3; w2 = 0; }
        if (r) {
            w0 = (w0 >> r) | (w1 << (32 - r));
            w1 = (w1 >> r) | (w2 << (32 - r));
        }
        x.lo = ((uint64_t)w1 << 32) | w0;        /* < 2^62 */
#endif
    }
#if !defined(__AVR__)
    *bp = bits;
#endif
    *kp = k;
    return x.lo;
}

#if FR_M0_ASM
/* fr_isqrt128 in Thumb-1 (the C below is fr_isqrt128_c, which
 * tests/c/thumb1_tests.c compares with it and with a digit-by-digit root on
 * the chip). The cut x >> 2k (bits > 62) is the top two words of x << L,
 * L = clz128(x) & ~1, shifted right by 2 (2k = 66 - L), and its estimate's
 * word hi = c >> 30 is the top one: the words A:B:C from the highest non-zero
 * word, one clz, two double-word shifts (register shifts by 32 give 0 here,
 * so L = 0 needs no branch); then the estimate, the remainder and the walk of
 * the C in registers: up (rem >= 2r + 1) or, after a down walk, done; and
 * r << k by two shifts. */
__asm__(".pushsection .text.fr_isqrt128,\"ax\",%progbits\n"
        ".syntax unified\n"
        ".thumb\n"
        ".global fr_isqrt128\n"
        ".type fr_isqrt128, %function\n"
        ".thumb_func\n"
        "fr_isqrt128:\n"                         /* x's words r0 (lowest) .. r3 */
        "\tpush {r4, r5, r6, r7, lr}\n"
        "\tmovs r7, #33\n"                      /* k = 33 - L/2 */
        "\tcmp r3, #0\n"
        "\tbne 1f\n"
        "\tmovs r7, #17\n"
        "\tmovs r3, r2\n"
        "\tmovs r2, r1\n"
        "\tmovs r1, r0\n"
        "\tcmp r3, #0\n"
        "\tbne 1f\n"
        "\tlsrs r0, r2, #30\n"                  /* x < 2^64 */
        "\tbne 2f\n"
        "\tmovs r0, r1\n"                       /* below 2^62: fr_isqrt64, exact */
        "\tmovs r1, r2\n"
        "\tbl fr_isqrt64\n"
        "\tmovs r1, #0\n"
        "\tpop {r4, r5, r6, r7, pc}\n"
        "2:\tmovs r3, r2\n"                     /* [2^62, 2^64): k = 1, L = 64 */
        "\tmovs r2, r1\n"
        "\tmovs r1, #0\n"
        "\tmovs r7, #1\n"
        /* A:B:C in r3:r2:r1; clz(A) in r4, by A's top non-zero byte */
        "1:\tlsrs r5, r3, #16\n"
        "\tbeq 43f\n"
        "\tlsrs r0, r5, #8\n"
        "\tbne 41f\n"
        "\tldr r4, =fr_clz8\n"                  /* [2^16, 2^24) */
        "\tldrb r4, [r4, r5]\n"
        "\tadds r4, #8\n"
        "\tb 45f\n"
        "43:\tlsrs r5, r3, #8\n"
        "\tbeq 44f\n"
        "\tldr r4, =fr_clz8\n"                  /* [2^8, 2^16) */
        "\tldrb r4, [r4, r5]\n"
        "\tadds r4, #16\n"
        "\tb 45f\n"
        "44:\tldr r4, =fr_clz8\n"               /* below 2^8 */
        "\tldrb r4, [r4, r3]\n"
        "\tadds r4, #24\n"
        "\tb 45f\n"
        "41:\tldr r4, =fr_clz8\n"               /* from 2^24 */
        "\tldrb r4, [r4, r0]\n"
        "45:\n"
        "\tlsrs r4, r4, #1\n"
        "\tsubs r7, r7, r4\n"                   /* k */
        "\tlsls r4, r4, #1\n"                   /* L within the word */
        /* (A:B:C) << L: hi = Y3 in r0 (and r4), Y2 in r2 */
        "\tmovs r5, #32\n"
        "\tsubs r5, r5, r4\n"
        "\tmovs r0, r2\n"
        "\tlsrs r0, r5\n"
        "\tlsls r3, r4\n"
        "\torrs r0, r3\n"
        "\tlsrs r1, r5\n"
        "\tlsls r2, r4\n"
        "\torrs r2, r1\n"
        /* c = (Y3:Y2) >> 2 in r6:r5 */
        "\tlsrs r6, r0, #2\n"
        "\tlsls r1, r0, #30\n"
        "\tlsrs r5, r2, #2\n"
        "\torrs r5, r1\n"
        "\tmovs r4, r0\n"
        "\tbl fr_rsqrt32\n"
        /* p = hi y in r3:r0 */
        "\tlsrs r1, r0, #16\n"
        "\tlsrs r3, r4, #16\n"
        "\tuxth r0, r0\n"
        "\tuxth r4, r4\n"
        "\tmovs r2, r0\n"
        "\tmuls r2, r3\n"
        "\tmuls r3, r1\n"
        "\tmuls r1, r4\n"
        "\tmuls r0, r4\n"
        "\tadds r2, r2, r1\n"
        "\tbcc 5f\n"
        "\tmovs r4, #1\n"
        "\tlsls r4, r4, #16\n"
        "\tadds r3, r3, r4\n"
        "5:\tlsls r1, r2, #16\n"
        "\tlsrs r2, r2, #16\n"
        "\tadds r0, r0, r1\n"
        "\tadcs r3, r2\n"
        /* r = (p >> 31) + 1 in r4 (at most 2^31 + 2^16): the walk ends at the same
         * floor from any start, and from one above the estimate (most often 1
         * or 0 below the root) it is more often down, where no test up follows */
        "\tlsls r0, r0, #1\n"
        "\tadcs r3, r3\n"
        "\tadds r4, r3, #1\n"
        /* rem = c - r^2 in r6:r5 (r^2 as fr_usq30_asm: 2 h l < 2^32) */
        "\tlsrs r1, r4, #16\n"
        "\tuxth r0, r4\n"
        "\tmovs r2, r0\n"
        "\tmuls r2, r1\n"
        "\tlsls r2, r2, #1\n"
        "\tmuls r0, r0\n"
        "\tmuls r1, r1\n"
        "\tlsls r3, r2, #16\n"
        "\tlsrs r2, r2, #16\n"
        "\tadds r0, r0, r3\n"
        "\tadcs r1, r2\n"
        "\tmovs r3, #0\n"
        "\tsubs r5, r5, r0\n"
        "\tsbcs r6, r1\n"
        "\tbmi 7f\n"
        /* up while rem >= 2r + 1: rem -= 2r + 1, r++; by one word where rem
         * and 2r do fit one (rem < 2^32, r < 2^31), by two where not */
        "6:\tcmp r6, #0\n"
        "\tbne 67f\n"
        "\tlsls r0, r4, #1\n"
        "\tbcs 67f\n"
        "\tcmp r5, r0\n"
        "\tbls 8f\n"
        "\tsubs r5, r5, r0\n"
        "\tsubs r5, #1\n"
        "\tadds r4, #1\n"
        "\tb 6b\n"
        "67:\tadds r0, r4, r4\n"
        "\tmovs r1, #0\n"
        "\tadcs r1, r3\n"
        "\tadds r0, #1\n"
        "\tmovs r2, r5\n"
        "\tsubs r2, r2, r0\n"
        "\tmovs r0, r6\n"
        "\tsbcs r0, r1\n"
        "\tbmi 8f\n"
        "\tmovs r5, r2\n"
        "\tmovs r6, r0\n"
        "\tadds r4, #1\n"
        "\tb 6b\n"
        /* down while rem < 0: r--, rem += 2r + 1 (then rem < 2r + 1: done) */
        "7:\tsubs r4, #1\n"
        "\tadds r0, r4, r4\n"
        "\tadcs r6, r3\n"
        "\tadds r0, #1\n"
        "\tadds r5, r5, r0\n"
        "\tadcs r6, r3\n"
        "\tbmi 7b\n"
        /* r << k, k in [1, 32] (a shift by 32 gives 0, by 0 the value) */
        "8:\tmovs r1, r4\n"
        "\tmovs r2, #32\n"
        "\tsubs r2, r2, r7\n"
        "\tlsrs r1, r2\n"
        "\tlsls r4, r7\n"
        "\tmovs r0, r4\n"
        "\tpop {r4, r5, r6, r7, pc}\n"
        ".ltorg\n"
        ".size fr_isqrt128, . - fr_isqrt128\n"
        ".syntax divided\n"
        ".popsection\n");
uint64_t fr_isqrt128_c(fr_i128 x)
#else
uint64_t fr_isqrt128(fr_i128 x)
#endif
{
    /* sqrt of the cut, scaled back by 2^k */
    unsigned k;
#if defined(__AVR__)
    uint32_t r = fr_isqrt64(isqrt128_cut(x, &k));
#else
    /* fr_isqrt64 of the cut, whose leading zeros the cut already knows (it
     * keeps bits - 2k bits, bits > 62): its clz not counted again */
    uint32_t r, hi;
    unsigned bits;
    uint64_t c = isqrt128_cut(x, &k, &bits);
    if (k == 0) {
        r = fr_isqrt64(c);
    } else {
        unsigned e = (64u - (bits - 2 * k)) & ~1u;   /* fr_clz64(c) & ~1 */
        hi = fr_top32(c, e);
#if defined(__ARM_ARCH_6M__) && !defined(FR_NO_ASM)
        {
            /* isqrt64_walk for c < 2^62 (e >= 2, so s >= 31): the estimate is
             * one word, below 2^31 + 2^16, and squares by fr_usq30_asm (its
             * high half at most 2^15); the same walk */
            uint64_t p = fr_umul32(hi, fr_rsqrt32(hi)), rr;
            unsigned s = 30u + e / 2;
            int64_t rem;
            r = s == 31 ? ((uint32_t)(p >> 32) << 1) | ((uint32_t)p >> 31)
                        : (uint32_t)(p >> 32) >> (s - 32);
            rr = fr_usq30_asm(r);
            rem = c >= rr ? (int64_t)(c - rr) : -(int64_t)(rr - c);
            while (rem < 0) {
                rem += 2 * (int64_t)r - 1;
                r--;
            }
            while (rem >= 2 * (int64_t)r + 1) {
                rem -= 2 * (int64_t)r + 1;
                r++;
            }
        }
#else
        r = isqrt64_walk(c, hi, fr_rsqrt32(hi), e);
#endif
    }
#endif
    /* r << k by words: a 64-bit shift by a variable amount is a call on the M0 */
    if (k == 0) return r;
#if defined(__AVR__)   /* fr_shl's byte moves (the root < 2^63), where these were three bit loops */
    return (uint64_t)fr_shl((int64_t)r, k);
#else
    return k >= 32 ? (uint64_t)(r << (k - 32)) << 32
                   : ((uint64_t)(r >> (32 - k)) << 32) | (uint32_t)(r << k);
#endif
}

/* w^2 for w <= 2^30 (fr_dir3's w < 2^30, fr_pow_q30's x), exactly: where
 * the widening product is built from halves, the two cross products are one
 * (2 h l < 2^31), three 16x16 products instead of four */
#if defined(__ARM_ARCH_6M__) && !defined(FR_NO_ASM)
/* in Thumb-1 assembly and in line (fr_fixed.h's fr_usq30_asm): 11
 * instructions where the C below and its call took 17 */
#define fr_usq30(w) fr_usq30_asm(w)
#else
static uint64_t fr_usq30(uint32_t w)
{
#if FR_SLOW_WIDE_MUL && !defined(__AVR__)
    uint32_t h = w >> 16, l = w & 0xffffu, hl2 = 2u * h * l, ll = l * l, lo = ll + (hl2 << 16);
    uint32_t hi = h * h + (hl2 >> 16) + (lo < ll ? 1u : 0u);
    return ((uint64_t)hi << 32) | lo;
#else
    return fr_umul32(w, w);
#endif
}
#endif

#if FR_THUMB1 && !FR_M0_ASM
/* fr_dir3 where every v_i fits 32 bits (a hit's L - p in most scenes), in
 * 32-bit words and unrolled: the same integers, where the general form's
 * 64-bit magnitudes and arrays go through the stack on Thumb-1. False (the
 * general form decides) where a v_i does not fit or v is zero. */
static bool dir3_words(const int64_t v[3], fr_dir *d)
{
    uint64_t u0 = (uint64_t)v[0], u1 = (uint64_t)v[1], u2 = (uint64_t)v[2], q;
    uint32_t l0 = (uint32_t)u0, l1 = (uint32_t)u1, l2 = (uint32_t)u2;
    uint32_t m0, m1, m2, top, w0, w1, w2, slo, shi, t;
    unsigned bits;
    /* v_i fits when its high word is its low word's sign */
    if (((uint32_t)(u0 >> 32) + (l0 >> 31)) | ((uint32_t)(u1 >> 32) + (l1 >> 31)) |
        ((uint32_t)(u2 >> 32) + (l2 >> 31))) return false;
    m0 = l0 >> 31 ? 0u - l0 : l0;
    m1 = l1 >> 31 ? 0u - l1 : l1;
    m2 = l2 >> 31 ? 0u - l2 : l2;
    top = m0 > m1 ? m0 : m1;
    if (m2 > top) top = m2;
    if (top == 0) return false;
    bits = 32u - FR_CLZ32(top);
    if (bits > 30) {
        w0 = m0 >> (bits - 30);
        w1 = m1 >> (bits - 30);
        w2 = m2 >> (bits - 30);
    } else {
        w0 = m0 << (30 - bits);
        w1 = m1 << (30 - bits);
        w2 = m2 << (30 - bits);
    }
    d->bits = (uint8_t)bits;
    q = fr_usq30(w0);
    slo = (uint32_t)q;
    shi = (uint32_t)(q >> 32);
    q = fr_usq30(w1);
    t = slo + (uint32_t)q;
    shi += (uint32_t)(q >> 32) + (t < slo ? 1u : 0u);
    q = fr_usq30(w2);
    slo = t + (uint32_t)q;
    shi += (uint32_t)(q >> 32) + (slo < t ? 1u : 0u);
    /* as below: s < 2^60 takes e = 4 (s >> 28), else e = 2 (s >> 30) */
    if ((shi >> 28) == 0) {
        d->y = fr_rsqrt32((shi << 4) | (slo >> 28));
        d->sh = 30u;
    } else {
        d->y = fr_rsqrt32((shi << 2) | (slo >> 30));
        d->sh = 31u;
    }
    d->w[0] = l0 >> 31 ? -(int32_t)w0 : (int32_t)w0;
    d->w[1] = l1 >> 31 ? -(int32_t)w1 : (int32_t)w1;
    d->w[2] = l2 >> 31 ? -(int32_t)w2 : (int32_t)w2;
    return true;
}
#endif

#if FR_M0_ASM
/* fr_dir3 in Thumb-1 where every v_i fits 32 bits (a hit's L - p in most
 * scenes; fr_dir3_wide, the C form below, takes the rest and is the
 * reference tests/c/thumb1_tests.c compares with): the six words by one LDM,
 * the bits of the largest magnitude as those of the three ORed (one byte's
 * clz from fr_clz8), and the sum of squares from 16-bit halves h, l with the
 * three h l summed in one word (each < 2^30) and placed once: 28
 * instructions for the squares where fr_usq30 and the sums took 37; ~92 and
 * fr_rsqrt32's where GCC's dir3_words took 148. */
__asm__(".syntax unified\n"
        ".thumb\n"
        /* v in r0, d in ip -> d's w and bits stored, fr_rsqrt32's x in r0 and
         * sh in r5, or a branch to wide (a v_i beyond 32 bits; r0 = v + 24)
         * or zero (v = 0, r0 = 0); r1-r7 clobbered */
        ".macro FR_M0_DIR3 wide, zero\n"
        "\tldmia r0!, {r2, r3, r4, r5, r6, r7}\n"  /* l0 h0 l1 h1 l2 h2 */
        /* v_i fits when its high word is its low word's sign mask: then the
         * high words r3 r5 r7 are the masks, and m_i = |l_i| */
        "\tasrs r1, r2, #31\n"
        "\tcmp r1, r3\n"
        "\tbne 28f\n"
        "\tasrs r1, r4, #31\n"
        "\tcmp r1, r5\n"
        "\tbne 28f\n"
        "\tasrs r1, r6, #31\n"
        "\tcmp r1, r7\n"
        "\tbne 28f\n"
        "\teors r2, r3\n"
        "\tsubs r2, r2, r3\n"
        "\teors r4, r5\n"
        "\tsubs r4, r4, r5\n"
        "\teors r6, r7\n"
        "\tsubs r6, r6, r7\n"
        "\tmovs r0, r2\n"
        "\torrs r0, r4\n"
        "\torrs r0, r6\n"
        "\tbeq 29f\n"                            /* v = 0: false */
        /* sl = 30 - bits (bits = 32 - clz), by the top non-zero byte */
        "\tlsrs r1, r0, #16\n"
        "\tbeq 23f\n"
        "\tlsrs r0, r1, #8\n"
        "\tbne 21f\n"
        "\tldr r0, =fr_clz8\n"                       /* [2^16, 2^24) */
        "\tldrb r0, [r0, r1]\n"
        "\tadds r0, #6\n"
        "\tb 25f\n"
        /* (the rare paths, out of the way and within a branch's reach) */
        "31:\tlsls r0, r3, #2\n"
        "\tlsrs r2, r2, #30\n"
        "\torrs r0, r2\n"
        "\tmovs r5, #31\n"
        "\tb 32f\n"
        "26:\tmovs r1, #30\n"                    /* bits > 30: w = m >> (bits - 30) */
        "\tsubs r1, r1, r0\n"
        "\tnegs r0, r0\n"
        "\tlsrs r2, r0\n"
        "\tlsrs r4, r0\n"
        "\tlsrs r6, r0\n"
        "\tb 27f\n"
        "28:\tb \\wide\n"
        "29:\tb \\zero\n"
        "23:\tlsrs r1, r0, #8\n"
        "\tbeq 24f\n"
        "\tldr r0, =fr_clz8\n"                       /* [2^8, 2^16) */
        "\tldrb r0, [r0, r1]\n"
        "\tadds r0, #14\n"
        "\tb 25f\n"
        "24:\tldr r1, =fr_clz8\n"                   /* below 2^8 */
        "\tldrb r0, [r1, r0]\n"
        "\tadds r0, #22\n"
        "\tb 25f\n"
        "21:\tldr r1, =fr_clz8\n"                   /* from 2^24 */
        "\tldrb r0, [r1, r0]\n"
        "\tsubs r0, #2\n"
        "\tbmi 26b\n"
        /* bits, and w = m << (30 - bits) */
        "25:\tmovs r1, #30\n"
        "\tsubs r1, r1, r0\n"
        "\tlsls r2, r0\n"
        "\tlsls r4, r0\n"
        "\tlsls r6, r0\n"
        "27:\tmov r0, ip\n"
        "\tstrb r1, [r0, #20]\n"
        "\tmovs r1, r2\n"
        "\teors r1, r3\n"
        "\tsubs r1, r1, r3\n"
        "\tstr r1, [r0]\n"
        "\tmovs r1, r4\n"
        "\teors r1, r5\n"
        "\tsubs r1, r1, r5\n"
        "\tstr r1, [r0, #4]\n"
        "\tmovs r1, r6\n"
        "\teors r1, r7\n"
        "\tsubs r1, r1, r7\n"
        "\tstr r1, [r0, #8]\n"
        /* s = sum of w_i^2 = H 2^32 + X 2^17 + L */
        "\tlsrs r3, r2, #16\n"
        "\tuxth r2, r2\n"
        "\tmovs r5, r2\n"
        "\tmuls r5, r3\n"                       /* X = h0 l0 */
        "\tmuls r3, r3\n"                       /* H = h0^2 */
        "\tmuls r2, r2\n"                       /* L = l0^2 */
        "\tlsrs r0, r4, #16\n"
        "\tuxth r4, r4\n"
        "\tmovs r1, r4\n"
        "\tmuls r1, r0\n"
        "\tmuls r0, r0\n"
        "\tmuls r4, r4\n"
        "\tadds r5, r5, r1\n"
        "\tadds r2, r2, r4\n"
        "\tadcs r3, r0\n"
        "\tlsrs r0, r6, #16\n"
        "\tuxth r6, r6\n"
        "\tmovs r1, r6\n"
        "\tmuls r1, r0\n"
        "\tmuls r0, r0\n"
        "\tmuls r6, r6\n"
        "\tadds r5, r5, r1\n"
        "\tadds r2, r2, r6\n"
        "\tadcs r3, r0\n"
        "\tlsls r0, r5, #17\n"
        "\tlsrs r5, r5, #15\n"
        "\tadds r2, r2, r0\n"
        "\tadcs r3, r5\n"                       /* s in r3:r2 */
        /* s < 2^60: fr_rsqrt32(s >> 28), sh 30; else fr_rsqrt32(s >> 30), sh 31 */
        "\tmovs r5, #30\n"
        "\tlsrs r0, r3, #28\n"
        "\tbne 31b\n"
        "\tlsls r0, r3, #4\n"
        "\tlsrs r2, r2, #28\n"
        "\torrs r0, r2\n"
        "32:\n"
        ".endm\n"
        
        ".syntax divided\n");
__asm__(".pushsection .text.fr_dir3,\"ax\",%progbits\n"
        ".syntax unified\n"
        ".thumb\n"
        ".global fr_dir3\n"
        ".type fr_dir3, %function\n"
        ".thumb_func\n"
        "fr_dir3:\n"
        "\tpush {r4, r5, r6, r7, lr}\n"
        "\tmov ip, r1\n"                        /* d */
        "\tFR_M0_DIR3 8f, 9f\n"
        "\tmov r4, ip\n"
        "\tbl fr_rsqrt32\n"
        "\tstr r0, [r4, #12]\n"
        "\tstr r5, [r4, #16]\n"
        "\tmovs r0, #1\n"
        "9:\tpop {r4, r5, r6, r7, pc}\n"
        "8:\tsubs r0, #24\n"                    /* a v_i beyond 32 bits: the C form */
        "\tmov r1, ip\n"
        "\tbl fr_dir3_wide\n"
        "\tpop {r4, r5, r6, r7, pc}\n"
        ".ltorg\n"
        ".size fr_dir3, . - fr_dir3\n"
        ".syntax divided\n"
        ".popsection\n");
typedef char fr_dir_bits_layout[offsetof(fr_dir, bits) == 20 ? 1 : -1];
bool fr_dir3_wide(const int64_t v[3], fr_dir *d)
#else
bool fr_dir3(const int64_t v[3], fr_dir *d)
#endif
{
    uint64_t m[3], top, s;
    uint32_t w[3];
    unsigned bits, e;
    int i;
#if FR_THUMB1 && !FR_M0_ASM
    if (dir3_words(v, d)) return true;
#endif
    for (i = 0; i < 3; i++) m[i] = mag64(v[i]);
    top = m[0] > m[1] ? m[0] : m[1];
    if (m[2] > top) top = m[2];
    if (top == 0) return false;
    /* bring the largest magnitude into [2^29, 2^30): the sum of squares then
     * lies in [2^58, 3 * 2^60) */
    /* (32-bit shifts when they suffice: a 64-bit one is a call on the M0) */
#if defined(__AVR__)
    /* the same cut, m << (30 - bits) or m >> (bits - 30), as one top word of
     * m << (62 - bits) (bits <= 62): fr_top32's byte moves for the AVR's loops */
    bits = 64u - fr_clz64(top);
    for (i = 0; i < 3; i++) w[i] = fr_top32(m[i], 62u - bits);
#else
    if ((top >> 32) == 0) {
        bits = 32u - FR_CLZ32((uint32_t)top);
        for (i = 0; i < 3; i++)
            w[i] = bits > 30 ? (uint32_t)m[i] >> (bits - 30) : (uint32_t)m[i] << (30 - bits);
    } else {
        bits = 64u - fr_clz64(top);
        for (i = 0; i < 3; i++) w[i] = (uint32_t)(m[i] >> (bits - 30));
    }
#endif
    d->bits = (uint8_t)bits;
    s = fr_usq30(w[0]) + fr_usq30(w[1]) + fr_usq30(w[2]);
    /* s 2^e / 2^64 in [1/4, 1) for even e: e = 4 below 2^60, else 2; then
     * w / sqrt(s) in Q.30 = w y 2^(e/2) / 2^32 */
#if defined(__AVR__)   /* s >> 60 from the top word: a 64-bit shift is a library loop there */
    e = fr_hi32(s) < ((uint32_t)1 << 28) ? 4u : 2u;   /* (a compare: >> 28 is a loop there) */
#else
    e = (s >> 60) == 0 ? 4u : 2u;
#endif
    d->y = fr_rsqrt32(e == 4 ? fr_u64_bits(s, 28) : fr_u64_bits(s, 30));
    d->sh = e == 4 ? 30u : 31u;
#if defined(__AVR__)   /* the sign from the top byte, where avr-gcc calls a comparison */
    for (i = 0; i < 3; i++) d->w[i] = FR_NEG64_AT(&v[i]) ? -(int32_t)w[i] : (int32_t)w[i];
#else
    for (i = 0; i < 3; i++) d->w[i] = v[i] < 0 ? -(int32_t)w[i] : (int32_t)w[i];
#endif
    return true;
}

#if FR_M0_ASM
/* fr_dir_dot in Thumb-1 (the C below is fr_dir_dot_c, which
 * tests/c/thumb1_tests.c compares with it on the chip): the three signed
 * products of 16-bit halves summed into one pair of words (each product's two
 * middle terms added first, in one word but for an overflow, FR_M0_DOT3_FIX),
 * the Q.30 rounding from the dot's bit 29 by the carry, the sign as a mask,
 * and the variable 2^sh as mag << (31 - sh) then a fixed 2^31 (2 mag < 2^32
 * since |d30| < 2^30.9). Offsets: w 0,
 * y 12, sh 16. */
__asm__(".syntax unified\n"
        ".thumb\n"
        /* a in d (r0), b in r1 (int32[3]) -> a . b in r6:r2; d kept, r1, r3, r5, r7,
         * t (r4) and ip clobbered (d, t = r4, r0 for a pointer in r4) */
        /* one more product n_i w_i (n_i in r3, w_i in t) into r6:r2; ovf: the
         * label of its overflowed middle sum (FR_M0_DOT3_FIX) */
        ".macro FR_M0_DOT_ADD t, ovf\n"
        "\tasrs r1, r3, #16\n"
        "\tasrs r7, \\t, #16\n"
        "\tuxth r3, r3\n"
        "\tuxth \\t, \\t\n"
        "\tmovs r5, r3\n"
        "\tmuls r5, r7\n"
        "\tmuls r7, r1\n"
        "\tmuls r1, \\t\n"
        "\tmuls r3, \\t\n"
        "\tadds r2, r2, r3\n"
        "\tadcs r6, r7\n"
        "\tadds r5, r5, r1\n"
        "\tbvs \\ovf\\()f\n"
        "\tlsls r3, r5, #16\n"
        "\tasrs r5, r5, #16\n"
        "\tadds r2, r2, r3\n"
        "\tadcs r6, r5\n"
        ".endm\n"
        /* a middle sum that overflowed at label ovf: add it, then 2^16 in the
         * high word of the sign the pattern lacks (alt), and back to its term's end */
        ".macro FR_M0_DOT3_FIX1 ovf, alt, back\n"
        "\\ovf:\tlsls r3, r5, #16\n"
        "\tasrs r5, r5, #16\n"
        "\tadds r2, r2, r3\n"
        "\tadcs r6, r5\n"
        "\tmovs r3, #1\n"
        "\tlsls r3, r3, #16\n"
        "\tcmp r5, #0\n"
        "\tblt \\alt\\()f\n"
        "\tsubs r6, r6, r3\n"
        "\tb \\back\\()b\n"
        "\\alt:\tadds r6, r6, r3\n"
        "\tb \\back\\()b\n"
        ".endm\n"
        ".macro FR_M0_DOT3 d=r0, t=r4\n"
        /* n0 w0 -> (r2, r6) */
        "\tldr r2, [r1]\n"
        "\tldr r3, [\\d]\n"
        "\tasrs \\t, r2, #16\n"
        "\tasrs r6, r3, #16\n"
        "\tuxth r2, r2\n"
        "\tuxth r3, r3\n"
        "\tmovs r5, r2\n"
        "\tmuls r5, r6\n"
        "\tmuls r6, \\t\n"
        "\tmuls \\t, r3\n"
        "\tmuls r2, r3\n"
        "\tadds r5, r5, \\t\n"               /* the two middle products, V if the sum overflows */
        "\tbvs 46f\n"
        "\tlsls r3, r5, #16\n"
        "\tasrs r5, r5, #16\n"
        "\tadds r2, r2, r3\n"
        "\tadcs r6, r5\n"
        "56:\n"
        /* + n1 w1 (n2 waits in ip) */
        "\tldr r3, [r1, #4]\n"
        "\tldr r1, [r1, #8]\n"
        "\tmov ip, r1\n"
        "\tldr \\t, [\\d, #4]\n"
        "\tFR_M0_DOT_ADD \\t, 47\n"
        "57:\n"
        /* + n2 w2 */
        "\tmov r3, ip\n"
        "\tldr \\t, [\\d, #8]\n"
        "\tFR_M0_DOT_ADD \\t, 48\n"
        "58:\n"
        ".endm\n"
        /* FR_M0_DOT3's rare paths, after its caller's return (within a BVS's
         * reach): a middle sum that overflowed 32 bits (|n_i| > 2^30, at most
         * 2^30 + 2^22, can make it 2^31.01) is its 32-bit pattern and 2^32 more
         * of the sign the pattern lacks, i.e. 2^16 in the high word */
        ".macro FR_M0_DOT3_FIX\n"
        "\tFR_M0_DOT3_FIX1 46, 66, 56\n"
        "\tFR_M0_DOT3_FIX1 47, 67, 57\n"
        "\tFR_M0_DOT3_FIX1 48, 68, 58\n"
        ".endm\n"
        /* the fr_dir in d (r0), n in r1 -> fr_dir_dot(d, n) in r0; r1-r7 and ip clobbered */
        ".macro FR_M0_DOT d=r0, t=r4\n"
        "\tFR_M0_DOT3 \\d, \\t\n"
        /* d30 = (dot >> 30) + bit 29 (MOVS keeps C) */
        "\tlsrs r3, r2, #30\n"
        "\tlsls r6, r6, #2\n"
        "\torrs r6, r3\n"
        "\tlsls r2, r2, #3\n"
        "\tmovs r3, #0\n"
        "\tadcs r6, r3\n"
        "\tasrs r7, r6, #31\n"        /* the sign mask */
        "\teors r6, r7\n"
        "\tsubs r6, r6, r7\n"         /* mag */
        "\tldr r1, [\\d, #12]\n"       /* y */
        "\tldr r3, [\\d, #16]\n"       /* sh, 30 or 31 */
        "\tmovs \\t, #31\n"
        "\tsubs \\t, \\t, r3\n"
        "\tlsls r6, \\t\n"
        /* mag y -> (r6, r4) */
        "\tlsrs r2, r6, #16\n"
        "\tlsrs \\t, r1, #16\n"
        "\tuxth r6, r6\n"
        "\tuxth r1, r1\n"
        "\tmovs r3, r6\n"
        "\tmuls r3, \\t\n"
        "\tmuls \\t, r2\n"
        "\tmuls r2, r1\n"
        "\tmuls r6, r1\n"
        "\tadds r3, r3, r2\n"
        "\tbcc 41f\n"
        "\tmovs r1, #1\n"
        "\tlsls r1, r1, #16\n"
        "\tadds \\t, \\t, r1\n"
        "41:\tlsls r2, r3, #16\n"
        "\tlsrs r3, r3, #16\n"
        "\tadds r6, r6, r2\n"
        "\tadcs \\t, r3\n"
        /* (p + 2^30) >> 31 = 2 hi + bit 31 + bit 30, with the sign */
        "\tlsls r6, r6, #1\n"
        "\tadcs \\t, \\t\n"
        "\tlsrs r6, r6, #31\n"
        "\tadds \\t, \\t, r6\n"
        "\teors \\t, r7\n"
        "\tsubs r0, \\t, r7\n"
        ".endm\n"
        ".syntax divided\n");
__asm__(".pushsection .text.fr_dir_dot,\"ax\",%progbits\n"
        ".syntax unified\n"
        ".thumb\n"
        ".global fr_dir_dot\n"
        ".type fr_dir_dot, %function\n"
        ".thumb_func\n"
        "fr_dir_dot:\n"
        "\tpush {r4, r5, r6, r7, lr}\n"
        "\tFR_M0_DOT\n"
        "\tpop {r4, r5, r6, r7, pc}\n"
        "\tFR_M0_DOT3_FIX\n"
        ".size fr_dir_dot, . - fr_dir_dot\n"
        ".syntax divided\n"
        ".popsection\n");
/* fk_dot_q30 (fr_num_fx64.h): fr_rsr_up(a . b, 30) as (a . b >> 30) + bit 29,
 * the sum of FR_M0_DOT3 */
__asm__(".pushsection .text.fr_dot3_q30,\"ax\",%progbits\n"
        ".syntax unified\n"
        ".thumb\n"
        ".global fr_dot3_q30\n"
        ".type fr_dot3_q30, %function\n"
        ".thumb_func\n"
        "fr_dot3_q30:\n"
        "\tpush {r4, r5, r6, r7, lr}\n"
        "\tFR_M0_DOT3\n"
        "\tlsrs r3, r2, #30\n"
        "\tlsls r0, r6, #2\n"
        "\torrs r0, r3\n"
        "\tasrs r1, r6, #30\n"
        "\tlsls r2, r2, #3\n"
        "\tmovs r3, #0\n"
        "\tadcs r0, r3\n"
        "\tadcs r1, r3\n"
        "\tpop {r4, r5, r6, r7, pc}\n"
        "\tFR_M0_DOT3_FIX\n"
        ".size fr_dot3_q30, . - fr_dot3_q30\n"
        ".syntax divided\n"
        ".popsection\n");
/* fr_dir3 then fr_dir_dot (0 for v = 0), as fk_light takes them, in one
 * frame: fr_rsqrt32 in line (FR_M0_RSQRT on r6, r7, which FR_M0_DIR3 leaves
 * free), n in lr, and no call or return between the three. */
__asm__(".pushsection .text.fr_dir3_dot,\"ax\",%progbits\n"
        ".syntax unified\n"
        ".thumb\n"
        ".global fr_dir3_dot\n"
        ".type fr_dir3_dot, %function\n"
        ".thumb_func\n"
        "fr_dir3_dot:\n"                         /* v in r0, d in r1, n in r2 */
        "\tpush {r4, r5, r6, r7, lr}\n"
        "\tmov ip, r1\n"
        "\tmov lr, r2\n"
        "\tFR_M0_DIR3 8f, 9f\n"
        "\tmov r4, ip\n"
        "\tFR_M0_RSQRT_FAST r6, r7\n"
        "\tstr r0, [r4, #12]\n"
        "\tstr r5, [r4, #16]\n"
        "\tmov r1, lr\n"
        "\tFR_M0_DOT r4, r0\n"                  /* d in r4, r0 its temporary */
        "9:\tpop {r4, r5, r6, r7, pc}\n"
        "8:\tsubs r0, #24\n"                    /* a v_i beyond 32 bits: the C forms */
        "\tmov r1, ip\n"
        "\tmov r4, ip\n"
        "\tmov r5, lr\n"
        "\tbl fr_dir3_wide\n"
        "\tcmp r0, #0\n"
        "\tbeq 9b\n"
        "\tmovs r0, r4\n"
        "\tmovs r1, r5\n"
        "\tbl fr_dir_dot\n"
        "\tpop {r4, r5, r6, r7, pc}\n"
        "\tFR_M0_DOT3_FIX\n"
        ".ltorg\n"
        ".size fr_dir3_dot, . - fr_dir3_dot\n"
        ".syntax divided\n"
        ".popsection\n");
typedef char fr_dir_layout[offsetof(fr_dir, w) == 0 && offsetof(fr_dir, y) == 12 &&
                           offsetof(fr_dir, sh) == 16 && sizeof(unsigned) == 4 ? 1 : -1];
int32_t fr_dir_dot_c(const fr_dir *d, const int32_t n[3])
#else
int32_t fr_dir_dot(const fr_dir *d, const int32_t n[3])
#endif
{
    /* |n . w| <= |n| |w| < 2^30.01 * 2^30.8: the dot fits, and so does it
     * rounded to Q.30 of |w| (< 2^31) */
    int64_t dot = fr_smul32(n[0], d->w[0]) + fr_smul32(n[1], d->w[1]) + fr_smul32(n[2], d->w[2]);
    int32_t d30 = (int32_t)fr_rsr_up(dot, 30);
    uint32_t mag = d30 < 0 ? 0u - (uint32_t)d30 : (uint32_t)d30;
    uint32_t r = fr_u64_rsr_up(fr_umul32(mag, d->y), d->sh);
    return d30 < 0 ? -(int32_t)r : (int32_t)r;
}

void fr_unit3(const int64_t v[3], int32_t out[3])
{
    fr_dir d;
    int i;
    if (!fr_dir3(v, &d)) {
        out[0] = out[1] = out[2] = 0;
        return;
    }
    for (i = 0; i < 3; i++) {
        uint32_t w = d.w[i] < 0 ? 0u - (uint32_t)d.w[i] : (uint32_t)d.w[i];
        uint64_t c = fr_u64_rsr_up(fr_umul32(w, d.y), d.sh);
        if (c > (uint64_t)FR_UNIT_ONE) c = FR_UNIT_ONE;
        out[i] = d.w[i] < 0 ? -(int32_t)c : (int32_t)c;
    }
}

#if FR_M0_ASM
/* fr_pow_q30 in Thumb-1 (the C below is fr_pow_q30_c, which
 * tests/c/thumb1_tests.c compares with it on the chip): the same squares and
 * products, each rounded as ((p >> 29) + 1) >> 1 (p <= 2^60, so p >> 29 is
 * one word) where GCC added 2^29 across two words; the products' middle
 * column cannot carry (both factors <= 2^30, so their high halves <= 2^14).
 * (Counts against GCC's: the commit messages.) */
__asm__(".pushsection .text.fr_pow_q30,\"ax\",%progbits\n"
        ".syntax unified\n"
        ".thumb\n"
        ".global fr_pow_q30\n"
        ".type fr_pow_q30, %function\n"
        ".thumb_func\n"
        "fr_pow_q30:\n"                          /* x in r0, n in r1 */
        "\tcmp r1, #0\n"
        "\tbne 1f\n"
        "\tmovs r0, #1\n"
        "\tlsls r0, r0, #30\n"
        "\tbx lr\n"
        ".macro FR_POW_SQ\n"                     /* r0 = (r0^2 + 2^29) >> 30, Z if 0 (LSRS) */
        "\tlsrs r3, r0, #16\n"
        "\tuxth r0, r0\n"
        "\tmovs r2, r0\n"
        "\tmuls r2, r3\n"
        "\tlsls r2, r2, #1\n"
        "\tmuls r0, r0\n"
        "\tmuls r3, r3\n"
        "\tlsls r4, r2, #16\n"
        "\tlsrs r2, r2, #16\n"
        "\tadds r0, r0, r4\n"
        "\tadcs r3, r2\n"
        "\tlsls r3, r3, #3\n"
        "\tlsrs r0, r0, #29\n"
        "\torrs r0, r3\n"
        "\tadds r0, #1\n"
        "\tlsrs r0, r0, #1\n"
        ".endm\n"
        "1:\tpush {r4, r5, r6, lr}\n"
        "\tlsrs r1, r1, #1\n"
        "\tbcs 3f\n"
        "2:\tFR_POW_SQ\n"                       /* n's low zeros: squares only */
        "\tbeq 9f\n"
        "\tlsrs r1, r1, #1\n"
        "\tbcc 2b\n"
        "3:\tbeq 9f\n"                          /* result = x^(2^j); no more bits: it */
        "\tmovs r5, r0\n"
        "4:\tFR_POW_SQ\n"
        "\tbeq 9f\n"
        "\tlsrs r1, r1, #1\n"
        "\tbcs 5f\n"
        "\tbne 4b\n"
        "\tb 6f\n"
        /* result = (result ux + 2^29) >> 30 */
        "5:\tlsrs r2, r5, #16\n"
        "\tlsrs r3, r0, #16\n"
        "\tuxth r5, r5\n"
        "\tuxth r4, r0\n"
        "\tmovs r6, r5\n"
        "\tmuls r6, r3\n"
        "\tmuls r3, r2\n"
        "\tmuls r2, r4\n"
        "\tmuls r5, r4\n"
        "\tadds r6, r6, r2\n"
        "\tlsls r2, r6, #16\n"
        "\tlsrs r6, r6, #16\n"
        "\tadds r5, r5, r2\n"
        "\tadcs r3, r6\n"
        "\tlsls r3, r3, #3\n"
        "\tlsrs r5, r5, #29\n"
        "\torrs r5, r3\n"
        "\tadds r5, #1\n"
        "\tlsrs r5, r5, #1\n"
        "\tcmp r1, #0\n"
        "\tbne 4b\n"
        "6:\tmovs r0, r5\n"
        "9:\tpop {r4, r5, r6, pc}\n"
        ".purgem FR_POW_SQ\n"
        ".size fr_pow_q30, . - fr_pow_q30\n"
        ".syntax divided\n"
        ".popsection\n");
int32_t fr_pow_q30_c(int32_t x, uint32_t n)
#else
int32_t fr_pow_q30(int32_t x, uint32_t n)
#endif
{
    int32_t result = FR_UNIT_ONE;
#if !defined(__AVR__)
    /* The same products, two of them cheaper: the first factor taken into
     * result is x itself (1.0 x rounds to x exactly), and x's squares by
     * fr_usq30 (x <= 2^30: one cross product). */
    uint32_t ux = (uint32_t)x;
    if (n == 0) return result;
    while (!(n & 1u)) {
        n >>= 1;
        ux = fr_u64_rsr_up(fr_usq30(ux), FR_UNIT_FRAC);
        if (ux == 0) return 0;
    }
    result = (int32_t)ux;
    n >>= 1;
    while (n != 0) {
        ux = fr_u64_rsr_up(fr_usq30(ux), FR_UNIT_FRAC);
        if (ux == 0) return 0;
        if (n & 1u) result = (int32_t)fr_umul_q30((uint32_t)result, ux);
        n >>= 1;
    }
    return result;
#endif
    while (n != 0) {
        if (n & 1u) result = (int32_t)fr_umul_q30((uint32_t)result, (uint32_t)x);
        n >>= 1;
        if (n != 0) x = (int32_t)fr_umul_q30((uint32_t)x, (uint32_t)x);
        /* a power that rounded to 0 stays 0: the same result, without the
         * remaining steps (most of a high exponent's pixels) */
        if (x == 0) return 0;
    }
    return result;
}
