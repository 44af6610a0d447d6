/* standalone.c - replays files (or every file in directories) through a
 * harness's LLVMFuzzerTestOneInput, so the corpus and crash reproducers run
 * in `make test` with any C compiler, without libFuzzer. */
#define _XOPEN_SOURCE 700
#include <dirent.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static uint8_t input[1 << 20];

static int replay(const char *path)
{
    FILE *f = fopen(path, "rb");
    size_t n;
    if (!f) {
        perror(path);
        return 1;
    }
    n = fread(input, 1, sizeof input, f);
    fclose(f);
    LLVMFuzzerTestOneInput(input, n);
    return 0;
}

int main(int argc, char **argv)
{
    int i, bad = 0, count = 0;
    for (i = 1; i < argc; i++) {
        struct stat st;
        DIR *d;
        struct dirent *e;
        if (stat(argv[i], &st) != 0) continue;   /* e.g. no crash reproducers yet */
        if (!S_ISDIR(st.st_mode)) {
            bad |= replay(argv[i]);
            count++;
            continue;
        }
        d = opendir(argv[i]);
        while (d && (e = readdir(d)) != NULL) {
            char path[4096];
            if (e->d_name[0] == '.') continue;
            snprintf(path, sizeof path, "%s/%s", argv[i], e->d_name);
            bad |= replay(path);
            count++;
        }
        if (d) closedir(d);
    }
    printf("%s: replayed %d inputs\n", argv[0], count);
    return bad || count == 0;
}
