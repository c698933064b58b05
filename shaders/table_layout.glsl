// The fast path's impulse table (docs/spec.md §14), shared by its two programs: a window of
// u_tableSize cells starting at cell u_cell + u_tableOrigin, and TABLE_STRIDE vec4 per impulse:
// (x, y in the cell, weight w, carrier phase per radius unit), (carrier direction, 0, 0).
uniform ivec2 u_tableOrigin;  // the window's first cell, relative to u_cell
uniform ivec2 u_tableSize;    // the window's width and height, cells
#define TABLE_STRIDE 2u
