"""Gabor noise from the glsl330 target of `gabor snippet`, with moderngl and numpy only.

    gabor snippet --target glsl330 --out gabor330.frag
    python3 standalone.py gabor330.frag 512x512 noise.png   # or noise.npy

Renders the snippet's example entry point (view centred on the origin, zoom 1) into a float
framebuffer and saves the display value v = clamp(0.5 + 0.5 N / (3 sigma), 0, 1): as an
8-bit grey PNG (round(255 v), written with the standard library's zlib), or as a float32
H×W .npy array, row 0 = the top. Nothing of the gabor project is imported: the snippet
text is all it needs. Headless machines use EGL (Debian: libegl1 libgl1).
"""

import struct
import sys
import zlib

import moderngl
import numpy as np

VERTEX = """#version 330 core
void main() {  // one triangle covering the viewport
    vec2 corner = vec2(gl_VertexID == 1 ? 3.0 : -1.0, gl_VertexID == 2 ? 3.0 : -1.0);
    gl_Position = vec4(corner, 0.0, 1.0);
}
"""


def context() -> moderngl.Context:
    try:
        return moderngl.create_standalone_context(backend="egl")
    except Exception:  # a desktop session without EGL: the platform's default
        return moderngl.create_standalone_context()


def render(fragment: str, width: int, height: int) -> np.ndarray:
    ctx = context()
    program = ctx.program(vertex_shader=VERTEX, fragment_shader=fragment)
    program["viewResolution"] = (width, height)  # the view centre stays at the origin
    target = ctx.framebuffer([ctx.texture((width, height), 4, dtype="f4")])
    target.use()
    ctx.vertex_array(program, []).render(vertices=3)
    rgba = np.frombuffer(target.read(components=4, dtype="f4"), np.float32)
    return rgba.reshape(height, width, 4)[::-1, :, 0].copy()  # GL's bottom row first → top first


def png_bytes(values: np.ndarray) -> bytes:
    """An 8-bit grey PNG of values in [0, 1] (H×W, row 0 = top): round(255 v) per pixel."""
    grey = np.rint(np.clip(values, 0.0, 1.0) * 255.0).astype(np.uint8)
    rows = b"".join(b"\x00" + row.tobytes() for row in grey)  # filter type 0 per row

    def chunk(kind: bytes, data: bytes) -> bytes:
        return (struct.pack(">I", len(data)) + kind + data
                + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF))
    header = struct.pack(">IIBBBBB", grey.shape[1], grey.shape[0], 8, 0, 0, 0, 0)
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", header)
            + chunk(b"IDAT", zlib.compress(rows, 9)) + chunk(b"IEND", b""))


def main(argv: list[str]) -> int:
    if len(argv) != 3 or not argv[2].endswith((".png", ".npy")):
        print("usage: standalone.py SNIPPET.frag WxH OUT.png|OUT.npy", file=sys.stderr)
        return 2
    width, height = (int(n) for n in argv[1].split("x"))
    with open(argv[0]) as file:
        values = render(file.read(), width, height)
    if argv[2].endswith(".png"):
        with open(argv[2], "wb") as out:
            out.write(png_bytes(values))
    else:
        np.save(argv[2], values)
    print(f"{argv[2]}: {width}×{height}, v in [{values.min():.3f}, {values.max():.3f}]")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
