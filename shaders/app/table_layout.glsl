// The fast path's impulse table (docs/spec.md §14), shared by its two programs: a window of
// u_tableSize cells starting at cell u_cell + u_tableOrigin, each split into TABLE_SUB ×
// TABLE_SUB sub-cells; the table is sorted by sub-cell in row-major order over the whole
// window (sub-cell row by row), so the sub-cells of one row that a disc reaches are one
// contiguous range. TABLE_STRIDE vec4 per impulse: (x, y in its cell, weight w, carrier phase
// per radius unit), (carrier direction, its cell in the window as exact small floats).
uniform ivec2 u_tableOrigin;  // the window's first cell, relative to u_cell
uniform ivec2 u_tableSize;    // the window's width and height, cells
#define TABLE_STRIDE 2u
#ifndef TABLE_SUB
#define TABLE_SUB 4
#endif

// the sub-cell of an impulse at xi in cell `local` of the window: its row-major index
uint tableSubCell(ivec2 local, vec2 xi) {
    ivec2 s = min(ivec2(xi * float(TABLE_SUB)), ivec2(TABLE_SUB - 1));
    ivec2 at = local * TABLE_SUB + s;
    return uint(at.y * u_tableSize.x * TABLE_SUB + at.x);
}
