/* Every FMI 3.0 variable type, and arrays, as inputs, outputs and parameters
 * (Co-Simulation, FMI 3.0 only):
 *   y = enable ? u * (gains[1] + gains[2] + gains[3]) : 0,  scaled[k] = gains[k] u,
 *   count = n + round(10 t),  steps = {round(10 t), -round(10 t)},  positive = y > 0,
 *   tag = "t:" label,  y32 = 2 u32,  i8_out = -i8,  u8_out = u8 + 1,  i16_out = 2 i16,
 *   u16_out = u16 + 1,  u32_out = u32 + 1,  i64_out = 1000 i64,  u64_out = u64 + 1,
 *   mode_out = mode,  blob_out = blob reversed.
 *
 * Float64 vr: 0 u, 1 y. Int32 vr: 1000 n, 1001 count. Boolean vr: 2000 enable,
 * 2001 positive. String vr: 3000 label, 3001 tag. The rest: EXTRA below.
 */
#define MODEL_GUID "{6c0f1e2a-3b4d-4e5f-8a9b-types3000001}"
#define NX 0
#define NZ 0
#define NR 2
#define NI 2
#define NB 2
#define NS 2
#define NXF 8
#define NXI 18
#define NXB 2
#define STATE_VRS {0}
#define DER_VRS {0}
#define CS_STEP 0.01
/* vr, type, elements, offset into xf (floats), xi (integers) or xb (Binary). */
#define EXTRA                                                                              \
    {                                                                                      \
        {10, T_FLOAT32, 1, 0}, {11, T_FLOAT32, 1, 1}, {20, T_INT8, 1, 0}, {21, T_INT8, 1, 1}, \
        {22, T_UINT8, 1, 2}, {23, T_UINT8, 1, 3}, {24, T_INT16, 1, 4}, {25, T_INT16, 1, 5}, \
        {26, T_UINT16, 1, 6}, {27, T_UINT16, 1, 7}, {28, T_UINT32, 1, 8}, {29, T_UINT32, 1, 9}, \
        {30, T_INT64, 1, 10}, {31, T_INT64, 1, 11}, {32, T_UINT64, 1, 12}, {33, T_UINT64, 1, 13}, \
        {34, T_INT64, 1, 14}, {35, T_INT64, 1, 15}, {40, T_FLOAT64, 3, 2}, {41, T_FLOAT64, 3, 5}, \
        {42, T_INT32, 2, 16}, {50, T_BINARY, 1, 0}, {51, T_BINARY, 1, 1}                 \
    }
#include "fmi3_model.h"

static void model_start(Model *m) {
    m->r[0] = 0.0;
    m->i[0] = 0;
    m->b[0] = 1;
    strcpy(m->s[0], "a");
    for (int k = 0; k < 3; k++) m->xf[2 + k] = k + 1;
    m->xf[0] = 0.0f;
    m->xi[14] = 1;
    m->xb[0].size = 2;
    m->xb[0].bytes[0] = 0x01;
    m->xb[0].bytes[1] = 0xab;
}
static void model_derivatives(Model *m) {
    double sum = m->xf[2] + m->xf[3] + m->xf[4];
    long long tenths = llround(10.0 * m->time);
    m->r[1] = m->b[0] ? m->r[0] * sum : 0.0;
    for (int k = 0; k < 3; k++) m->xf[5 + k] = m->xf[2 + k] * m->r[0];
    m->i[1] = m->i[0] + (int)tenths;
    m->xi[16] = tenths;
    m->xi[17] = -tenths;
    m->b[1] = m->r[1] > 0;
    size_t len = strnlen(m->s[0], sizeof m->s[1] - 3);
    memcpy(m->s[1], "t:", 2);
    memcpy(m->s[1] + 2, m->s[0], len);
    m->s[1][2 + len] = '\0';
    m->xf[1] = (float)(2.0f * (float)m->xf[0]);
    m->xi[1] = -m->xi[0];
    m->xi[3] = m->xi[2] + 1;
    m->xi[5] = 2 * m->xi[4];
    m->xi[7] = m->xi[6] + 1;
    m->xi[9] = m->xi[8] + 1;
    m->xi[11] = 1000 * m->xi[10];
    m->xi[13] = m->xi[12] + 1;
    m->xi[15] = m->xi[14];
    m->xb[1].size = m->xb[0].size;
    for (size_t k = 0; k < m->xb[0].size; k++) m->xb[1].bytes[k] = m->xb[0].bytes[m->xb[0].size - 1 - k];
}
static void model_indicators(Model *m, double *z) { (void)m; (void)z; }
static void model_event(Model *m, int *changed, int *terminate, int *next_defined, double *next_time) {
    (void)m; (void)terminate; (void)next_defined; (void)next_time;
    *changed = 0;
}
