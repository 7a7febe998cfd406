/* Fixtures for locomap's LWPR port (src/models/lwpr.rs), written by the reference library
 * itself (Klanke, Vijayakumar & Schaal, "A library for locally weighted projection
 * regression", the C sources the benchmark paper's Python bindings wrap).
 *
 * Build and run with scripts/lwpr_fixtures.sh; it writes tests/fixtures/models/lwpr_library.json.
 *
 * Case "descriptor": locomap's descriptor (two land covers one-hot, slope / 10 deg), a smooth
 * cost per land cover plus a deterministic wiggle, the library's defaults with the benchmark
 * paper's LWPR+ (D_init = 10 I, alpha_init = 10).
 * Case "cross": the library's own 2-D example (cross.c: init_D 50 I, init_alpha 250,
 * w_gen 0.2), inputs from a fixed linear congruential sequence: two inputs varying inside
 * each field, so the PLS projections and the distance-metric learning are exercised.
 * Case "four": four inputs of very different spread, each linear in the target, so partial
 * least squares needs a third projection (fields add it). */
#include <lwpr.h>
#include <math.h>
#include <stdio.h>

/* Restarted at each generated case's seed. */
#ifndef FOUR_SEED
#define FOUR_SEED 12345
#endif
static unsigned long long lcg_state = 12345;
static double lcg(void) {
   lcg_state = lcg_state * 6364136223846793005ULL + 1442695040888963407ULL;
   return (double) (lcg_state >> 11) / 9007199254740992.0;
}

static double cross(double x1, double x2) {
   double a = exp(-10 * x1 * x1), b = exp(-50 * x2 * x2), c = 1.25 * exp(-5 * (x1 * x1 + x2 * x2));
   double m = a > b ? a : b;
   return m > c ? m : c;
}

static void print_row(const double *v, int n, int last) {
   int i;
   printf("    [");
   for (i = 0; i < n; i++) printf("%.17g%s", v[i], i + 1 < n ? ", " : "");
   printf("]%s\n", last ? "" : ",");
}

static void descriptor_sample(int k, double *x, double *y);

static void run_case(const char *name, unsigned long long seed, int n_in, double init_d, double init_alpha, double w_gen,
                     int n_train, void (*sample)(int, double *, double *), int n_pred,
                     void (*query)(int, double *), int last) {
   LWPR_Model model;
   double x[4], y, yp, conf, maxw, row[6];
   int k, i;
   lcg_state = seed;
   lwpr_init_model(&model, n_in, 1, name);
   lwpr_set_init_D_spherical(&model, init_d);
   lwpr_set_init_alpha(&model, init_alpha);
   model.w_gen = w_gen;
   printf("  {\n   \"name\": \"%s\", \"seed\": %llu, \"n_in\": %d, \"init_d\": %.17g, \"init_alpha\": %.17g, \"w_gen\": %.17g,\n",
          name, seed, n_in, init_d, init_alpha, w_gen);
   /* Every training row of the descriptor case; of the generated ones (the same LCG and
   ** formulas in the test) the first and last two, to check the test regenerates them. */
   printf("   \"n_train\": %d,\n   \"train\": [\n", n_train);
   for (k = 0; k < n_train; k++) {
      sample(k, x, &y);
      lwpr_update(&model, x, &y, &yp, &maxw);
      for (i = 0; i < n_in; i++) row[i] = x[i];
      row[n_in] = y;
      if (sample == descriptor_sample || k < 2 || k >= n_train - 2) {
         print_row(row, n_in + 1, k + 1 == n_train);
      }
   }
   {
      int more = 0;
      for (i = 0; i < model.sub[0].numRFS; i++) more += model.sub[0].rf[i]->nReg > 2;
      fprintf(stderr, "%s: %d fields, %d with more than two projections\n", name, model.sub[0].numRFS, more);
   }
   printf("   ],\n   \"fields\": %d,\n   \"predict\": [\n", model.sub[0].numRFS);
   for (k = 0; k < n_pred; k++) {
      query(k, x);
      lwpr_predict(&model, x, 0.0, &y, &conf, &maxw);
      for (i = 0; i < n_in; i++) row[i] = x[i];
      row[n_in] = y;
      row[n_in + 1] = conf;
      print_row(row, n_in + 2, k + 1 == n_pred);
   }
   printf("   ]\n  }%s\n", last ? "" : ",");
   lwpr_free_model(&model);
}

static void descriptor_sample(int k, double *x, double *y) {
   int lc = (k / 50) % 2;
   double s = (-25.0 + 50.0 * fmod(0.618033988749895 * k, 1.0)) / 10.0;
   x[0] = lc == 0; x[1] = lc == 1; x[2] = s;
   *y = (lc == 0 ? 0.2 + 0.15 * s * s : 0.5 + 0.2 * tanh(s)) + 0.03 * sin(12.9898 * k);
}
static void descriptor_query(int k, double *x) {
   int lc = k % 2;
   x[0] = lc == 0; x[1] = lc == 1; x[2] = (-30.0 + 60.0 * (k / 2) / 19.0) / 10.0;
}
static void cross_sample(int k, double *x, double *y) {
   (void) k;
   x[0] = 2.0 * lcg() - 1.0;
   x[1] = 2.0 * lcg() - 1.0;
   *y = cross(x[0], x[1]) + 0.1 * (lcg() - 0.5);
}
static void four_sample(int k, double *x, double *y) {
   (void) k;
   x[0] = 2.0 * lcg() - 1.0;
   x[1] = 2.0 * lcg() - 1.0;
   x[2] = 0.05 * (2.0 * lcg() - 1.0);
   x[3] = 0.0025 * (2.0 * lcg() - 1.0);
   *y = x[0] + 20.0 * x[2] + 200.0 * x[3] + 0.2 * x[1] * x[1] + 0.02 * (lcg() - 0.5);
}
static void four_query(int k, double *x) {
   x[0] = -0.9 + 1.8 * (k % 5) / 4.0;
   x[1] = -0.9 + 1.8 * ((k / 5) % 5) / 4.0;
   x[2] = 0.025 * sin(1.3 * k);
   x[3] = 0.0012 * cos(0.7 * k);
}
static void cross_query(int k, double *x) {
   x[0] = -1.0 + 2.0 * (k % 11) / 10.0;
   x[1] = -1.0 + 2.0 * (k / 11) / 10.0;
}

int main(void) {
   printf("{\n \"source\": \"github.com/miquelramirez/lwpr-lite eb9f0ff (the LWPR library's C core), defaults unless a case sets them\",\n \"cases\": [\n");
   run_case("descriptor", 0, 3, 10.0, 10.0, 0.1, 400, descriptor_sample, 40, descriptor_query, 0);
   run_case("cross", 12345, 2, 50.0, 250.0, 0.2, 3000, cross_sample, 121, cross_query, 0);
   run_case("four", FOUR_SEED, 4, 1.0, 50.0, 0.1, 20000, four_sample, 50, four_query, 1);
   printf(" ]\n}\n");
   return 0;
}
