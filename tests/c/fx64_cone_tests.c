/* fx64's highlight cone (fr_num_fx64.h, fk_hl_cone; docs/numerics.md, "The
 * highlight cone"), checked in double precision against the geometry it
 * bounds: over random spheres, viewers, lights and exponents, every pixel
 * whose ray meets the sphere and whose N.L is at most the cone's threshold
 * must have H.N at most z_n - 2^-9 (z_n: the largest H.N whose power rounds
 * to 0), so that skipping its highlight changes no image. It also checks that
 * the cone is not empty where it should hold (a test that a threshold of 0
 * everywhere would fail), and how close its worst pixel comes (printed).
 * Built for the default profile under UBSan (Makefile, test-c). */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "../../firmware/core/fr_num.h"

#define XORSHIFT_SEED 0x2545F4914F6CDD1Du
#include "xorshift.h"

static double unif(double lo, double hi) { return lo + (hi - lo) * (double)(rnd() >> 11) / 9007199254740992.0; }

static int32_t q12(double x) { return (int32_t)lround(x * 4096.0); }

static void unit(double v[3])
{
    double m = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    v[0] /= m; v[1] /= m; v[2] /= m;
}

static double dot(const double a[3], const double b[3]) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

int main(void)
{
    long checked = 0, skipped = 0, failures = 0, with_cone = 0, configs = 0;
    double worst = -1.0;   /* the largest H.N - z_n among skipped pixels */
    int trial;
    for (trial = 0; trial < 4000; trial++) {
        fr_scene s;
        fr_sphere *sp = &s.spheres[0];
        fk_frame f;
        fk_prep p;
        double C[3], R, V[3], L[3], z, thr;
        int k, i, j;
        memset(&s, 0, sizeof s);
        s.width = (uint16_t)(40 + rnd() % 200);
        s.height = (uint16_t)(30 + rnd() % 150);
        s.effects = FR_FX_DIFFUSE | FR_FX_HIGHLIGHTS;
        s.nlights = 1;
        s.nspheres = 1;
        /* a sphere near the image, sometimes huge or tiny, the viewer and the
         * light outside it, near or far */
        R = trial % 7 == 0 ? unif(0.5, 4.0) : trial % 5 == 0 ? unif(150.0, 600.0) : unif(8.0, 120.0);
        C[0] = unif(0.0, s.width);
        C[1] = unif(0.0, s.height);
        C[2] = unif(-R, 2.0 * R);
        V[0] = unif(-50.0, s.width + 50.0);
        V[1] = unif(-50.0, s.height + 50.0);
        V[2] = C[2] + R * unif(1.05, 8.0) + unif(0.0, 400.0);
        do {
            L[0] = C[0] + unif(-6.0, 6.0) * R;
            L[1] = C[1] + unif(-6.0, 6.0) * R;
            L[2] = unif(1.0, C[2] + 8.0 * R + 300.0);
        } while ((L[0] - C[0]) * (L[0] - C[0]) + (L[1] - C[1]) * (L[1] - C[1]) +
                 (L[2] - C[2]) * (L[2] - C[2]) < 1.02 * R * R);
        for (k = 0; k < 3; k++) {
            s.viewer[k] = q12(V[k]);
            s.lights[0][k] = q12(L[k]);
            sp->center[k] = q12(C[k]);
        }
        sp->radius = q12(R);
        sp->ks = 1 << 15;
        sp->kd = 1 << 15;
        sp->n = (uint16_t)(16u << (rnd() % 9));        /* 16 .. 4096 */
        fk_frame_init(&s, &f);
        fk_prep_sphere(&s, &f, sp, &p);
        configs++;
        if (p.hl_zero == 0) continue;
        if (p.hl_nl > 0) with_cone++;
        /* the scene as the kernel holds it (its coordinates rounded to Q.12) */
        for (k = 0; k < 3; k++) {
            V[k] = s.viewer[k] / 4096.0;
            L[k] = s.lights[0][k] / 4096.0;
            C[k] = sp->center[k] / 4096.0;
        }
        R = sp->radius / 4096.0;
        z = p.hl_zero / 32768.0;
        thr = p.hl_nl / 256.0;
        for (j = 0; j < s.height; j += 3)
            for (i = 0; i < s.width; i += 3) {
                double d[3] = {i - V[0], j - V[1], -V[2]}, m[3], a, b, c, disc, t, P[3], N[3], Lu[3],
                       Vu[3], H[3], hn;
                for (k = 0; k < 3; k++) m[k] = V[k] - C[k];
                a = dot(d, d);
                b = dot(d, m);
                c = dot(m, m) - R * R;
                disc = b * b - a * c;
                if (disc < 0) continue;
                t = (-b - sqrt(disc)) / a;
                for (k = 0; k < 3; k++) {
                    P[k] = V[k] + t * d[k];
                    N[k] = (P[k] - C[k]) / R;
                    Lu[k] = L[k] - P[k];
                    Vu[k] = V[k] - P[k];
                }
                unit(Lu);
                unit(Vu);
                if (dot(N, Lu) <= 0) continue;
                checked++;
                if (dot(N, Lu) > thr) continue;
                skipped++;
                for (k = 0; k < 3; k++) H[k] = Lu[k] + Vu[k];
                unit(H);
                hn = dot(H, N);
                if (hn - z > worst) worst = hn - z;
                if (hn > z - 1.0 / 512) {
                    if (failures < 5)
                        printf("fx64_cone: trial %d pixel (%d, %d): N.L %.6f <= %.6f but H.N %.6f > z %.6f - 2^-9\n",
                               trial, i, j, dot(N, Lu), thr, hn, z);
                    failures++;
                }
            }
    }
    printf("fx64_cone: %ld configurations, %ld with a cone; %ld lit pixels, %ld skipped by it; "
           "worst H.N - z_n of a skipped pixel %.4f; %ld failures\n",
           configs, with_cone, checked, skipped, worst, failures);
    /* not vacuous: most configurations have a cone, and it takes pixels */
    if (with_cone * 2 < configs || skipped * 10 < checked) {
        printf("fx64_cone: the cone is too often empty\n");
        return 1;
    }
    return failures ? 1 : 0;
}
