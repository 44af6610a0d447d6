/* The simulated device: the firmware's protocol loop and core, built for the
 * host, behind a pseudo-terminal (default) or a TCP socket. It prints one
 * line, "fixray-sim: pty /dev/pts/N" or "fixray-sim: tcp 127.0.0.1:PORT",
 * then serves until the host closes the link or sends SIGTERM.
 *
 * Ticks are this thread's CPU time in nanoseconds: real, but only as steady
 * as the machine it runs on. */
#define _XOPEN_SOURCE 700
#define _DEFAULT_SOURCE
#include <errno.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <arpa/inet.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <termios.h>
#include <time.h>
#include <unistd.h>

#include "../../proto/fr_device.h"

typedef struct {
    int fd;
    uint8_t buf[4096];
    size_t len, pos;
} posix_link;

static int link_getc(void *ctx)
{
    posix_link *l = ctx;
    while (l->pos == l->len) {
        ssize_t n = read(l->fd, l->buf, sizeof l->buf);
        if (n > 0) {
            l->len = (size_t)n;
            l->pos = 0;
        } else if (n < 0 && (errno == EINTR || errno == EAGAIN)) {
            continue;
        } else if (n < 0 && errno == EIO) {
            /* pty: no process has the other side open right now */
            struct timespec ts = {0, 20 * 1000 * 1000};
            nanosleep(&ts, NULL);
        } else {
            return FR_ERR_IO;
        }
    }
    return l->buf[l->pos++];
}

static int link_write(void *ctx, const uint8_t *p, size_t n)
{
    posix_link *l = ctx;
    while (n > 0) {
        ssize_t w = write(l->fd, p, n);
        if (w < 0) {
            if (errno == EINTR || errno == EAGAIN) continue;
            return FR_ERR_IO;
        }
        p += w;
        n -= (size_t)w;
    }
    return 0;
}

static uint64_t cpu_ns(void *ctx)
{
    struct timespec ts;
    (void)ctx;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return (uint64_t)ts.tv_sec * 1000000000u + (uint64_t)ts.tv_nsec;
}

static int open_pty(int *keep_slave)
{
    struct termios t;
    char *name;
    int m = posix_openpt(O_RDWR | O_NOCTTY);
    if (m < 0 || grantpt(m) < 0 || unlockpt(m) < 0 || !(name = ptsname(m))) {
        perror("fixray-sim: pty");
        exit(1);
    }
    /* hold the slave open so reads never see EIO between host sessions, and
     * make it raw so the line discipline never echoes or rewrites bytes */
    *keep_slave = open(name, O_RDWR | O_NOCTTY);
    if (*keep_slave < 0 || tcgetattr(*keep_slave, &t) < 0) {
        perror("fixray-sim: pty slave");
        exit(1);
    }
    cfmakeraw(&t);
    tcsetattr(*keep_slave, TCSANOW, &t);
    printf("fixray-sim: pty %s\n", name);
    fflush(stdout);
    return m;
}

static int open_tcp(int port)
{
    struct sockaddr_in a;
    socklen_t alen = sizeof a;
    int one = 1, c;
    int s = socket(AF_INET, SOCK_STREAM, 0);
    memset(&a, 0, sizeof a);
    a.sin_family = AF_INET;
    a.sin_port = htons((uint16_t)port);
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    setsockopt(s, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
    if (s < 0 || bind(s, (struct sockaddr *)&a, sizeof a) < 0 || listen(s, 1) < 0 ||
        getsockname(s, (struct sockaddr *)&a, &alen) < 0) {
        perror("fixray-sim: tcp");
        exit(1);
    }
    printf("fixray-sim: tcp 127.0.0.1:%d\n", ntohs(a.sin_port));
    fflush(stdout);
    c = accept(s, NULL, NULL);
    if (c < 0) {
        perror("fixray-sim: accept");
        exit(1);
    }
    setsockopt(c, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
    close(s);
    return c;
}

static uint8_t rx_buf[FR_RX_MAX];
static uint8_t line[3 * FR_MAX_WIDTH];
static fr_scene scene;
static fr_renderer renderer;
static fr_device dev;
static posix_link lnk;

int main(int argc, char **argv)
{
    int slave = -1;
    fr_port port;
    if (argc == 3 && strcmp(argv[1], "--tcp") == 0) {
        lnk.fd = open_tcp(atoi(argv[2]));
    } else if (argc == 1 || (argc == 2 && strcmp(argv[1], "--pty") == 0)) {
        lnk.fd = open_pty(&slave);
    } else {
        fprintf(stderr, "usage: fixray-sim [--pty | --tcp PORT]   (PORT 0: any free port)\n");
        return 2;
    }
    port.getc = link_getc;
    port.write = link_write;
    port.ticks = cpu_ns;
    port.board = "posix";
    port.tick_unit = "ns-cpu";
    port.ctx = &lnk;
    fr_device_init(&dev, &port, rx_buf, sizeof rx_buf, line, &scene, &renderer);
    fr_device_run(&dev);
    if (slave >= 0) close(slave);
    return 0;
}
