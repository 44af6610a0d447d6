/* ticks.c - Timer1 at the CPU clock (prescaler 1): one tick is one cycle,
 * on a real Uno and under simavr alike. The 16-bit counter is extended by
 * its overflow interrupt.
 *
 * Each read restarts the counter, like the Cortex-M ports: an interval
 * between two reads then contains the same overflow interrupts whatever
 * the counter's phase was when it began (that phase depends on when the
 * host's bytes arrived), so a render's count is a function of the code
 * alone. The price is the few cycles between reading and clearing the
 * counter, the same on every read. */
#include <avr/interrupt.h>
#include <avr/io.h>

#include "uno.h"

static volatile uint16_t overflows;   /* since the last read */
static uint64_t total;

ISR(TIMER1_OVF_vect)
{
    overflows = (uint16_t)(overflows + 1u);
}

void uno_ticks_init(void)
{
    TCCR1A = 0;
    TCCR1B = _BV(CS10);     /* normal mode, clk/1 */
    TCNT1 = 0;
    TIFR1 = _BV(TOV1);
    TIMSK1 = _BV(TOIE1);
}

uint64_t uno_ticks(void)
{
    uint8_t sreg = SREG;
    uint16_t t, ov;
    cli();
    t = TCNT1;
    ov = overflows;
    /* an overflow not yet serviced counts if it came before t was read,
     * i.e. if t is small; a large t was read just before the wrap */
    if ((TIFR1 & _BV(TOV1)) && t < 0x8000u) ov = (uint16_t)(ov + 1u);
    TCNT1 = 0;
    TIFR1 = _BV(TOV1);
    overflows = 0;
    total += ((uint64_t)ov << 16) + t;
    SREG = sreg;
    return total;
}
