// Renders the gles300 target of `gabor snippet` (fetched from gabor.frag) into the canvas.
// The page's title ends as JSON {"ok": true|false, ...} so a headless browser can read it.
"use strict";

const VERTEX = `#version 300 es
void main() {  // one triangle covering the viewport
    vec2 corner = vec2(gl_VertexID == 1 ? 3.0 : -1.0, gl_VertexID == 2 ? 3.0 : -1.0);
    gl_Position = vec4(corner, 0.0, 1.0);
}`;
const CUTOFF = 0.05;       // GABOR_CUTOFF of the snippet
const CELL_PERIOD = 65536; // the seed uses cells modulo 2^16

function option(name, fallback) {
  return new URLSearchParams(location.search).get(name) ?? fallback;
}

function report(result) {
  document.title = JSON.stringify(result);
  document.getElementById("status").textContent = result.ok
    ? `${result.width}×${result.height}, centre ${result.center}, ${result.renderer}`
    : `error: ${result.error}`;
}

function compile(gl, type, source) {
  const shader = gl.createShader(type);
  gl.shaderSource(shader, source);
  gl.compileShader(shader);
  if (!gl.getShaderParameter(shader, gl.COMPILE_STATUS)) {
    throw new Error(gl.getShaderInfoLog(shader));
  }
  return shader;
}

// The host's half of the precision contract (docs/spec.md §2): split the view centre, in float64
// (every JavaScript number is one), into an integer cell and a fraction in cell units.
function anchor(center, radius) {
  const cells = center.map((c) => c / radius);
  const whole = cells.map(Math.floor);
  return {
    cell: whole.map((w) => ((w % CELL_PERIOD) + CELL_PERIOD) % CELL_PERIOD),
    frac: cells.map((c, i) => c - whole[i]),
  };
}

// bytes as base64 into the element `id`, for a headless reader of the DOM
function publish(id, bytes) {
  let text = "";
  for (const byte of bytes) text += String.fromCharCode(byte);
  document.getElementById(id).textContent = btoa(text);
}

function render(fragment) {
  const [width, height] = option("size", "512x512").split("x").map(Number);
  const center = option("center", "0,0").split(",").map(Number);
  const canvas = document.getElementById("noise");
  canvas.width = width;
  canvas.height = height;
  const gl = canvas.getContext("webgl2", { antialias: false, preserveDrawingBuffer: true });
  if (!gl) throw new Error("this browser has no WebGL2");

  const program = gl.createProgram();
  gl.attachShader(program, compile(gl, gl.VERTEX_SHADER, VERTEX));
  gl.attachShader(program, compile(gl, gl.FRAGMENT_SHADER, fragment));
  gl.linkProgram(program);
  if (!gl.getProgramParameter(program, gl.LINK_STATUS)) {
    throw new Error(gl.getProgramInfoLog(program));
  }
  gl.useProgram(program);

  // the radius r = sqrt(-ln cutoff / pi) / a, with a as the snippet's example #defines it
  const defined = /#define GABOR_A (\S+)/.exec(fragment);
  if (!defined) throw new Error("no #define GABOR_A: make the shader with gabor snippet --target gles300");
  const a = Number(defined[1]);
  const view = anchor(center, Math.sqrt(-Math.log(CUTOFF) / Math.PI) / a);
  gl.uniform2f(gl.getUniformLocation(program, "viewResolution"), width, height);
  gl.uniform2i(gl.getUniformLocation(program, "viewCenterCell"), ...view.cell);
  gl.uniform2f(gl.getUniformLocation(program, "viewCenterFrac"), ...view.frac);
  gl.viewport(0, 0, width, height);
  gl.drawArrays(gl.TRIANGLES, 0, 3);

  const result = { ok: true, width, height, center, renderer: gl.getParameter(gl.RENDERER) };
  const debug = gl.getExtension("WEBGL_debug_renderer_info");
  if (debug) result.renderer = gl.getParameter(debug.UNMASKED_RENDERER_WEBGL);
  if (option("readback", "0") === "1") {
    // the red channel, bottom row first (WebGL's origin is the bottom left): the canvas's
    // RGBA8, then the same draw into a float framebuffer for v unrounded
    const bytes = new Uint8Array(width * height * 4);
    gl.readPixels(0, 0, width, height, gl.RGBA, gl.UNSIGNED_BYTE, bytes);
    publish("pixels", bytes.filter((_, i) => i % 4 === 0));
    if (gl.getExtension("EXT_color_buffer_float")) {
      const texture = gl.createTexture();
      gl.bindTexture(gl.TEXTURE_2D, texture);
      gl.texStorage2D(gl.TEXTURE_2D, 1, gl.RGBA32F, width, height);
      gl.bindFramebuffer(gl.FRAMEBUFFER, gl.createFramebuffer());
      gl.framebufferTexture2D(gl.FRAMEBUFFER, gl.COLOR_ATTACHMENT0, gl.TEXTURE_2D, texture, 0);
      gl.drawArrays(gl.TRIANGLES, 0, 3);
      const floats = new Float32Array(width * height * 4);
      gl.readPixels(0, 0, width, height, gl.RGBA, gl.FLOAT, floats);
      publish("values", new Uint8Array(floats.filter((_, i) => i % 4 === 0).buffer));
    }
  }
  return result;
}

const SERVE = "open this page through a web server (browsers refuse to fetch gabor.frag from " +
  "file://): python3 -m http.server --bind 127.0.0.1 --directory examples/webgl 8000, then " +
  "http://127.0.0.1:8000/";

(location.protocol === "file:" ? Promise.reject(new Error(SERVE))
                               : fetch(option("shader", "gabor.frag")))
  .then((response) => {
    if (!response.ok) throw new Error(`${response.url}: ${response.status}; make it with ` +
                                      "gabor snippet --target gles300 --out gabor.frag");
    return response.text();
  })
  .then((fragment) => report(render(fragment)))
  .catch((error) => report({ ok: false, error: String(error.message || error) }));
