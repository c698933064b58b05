// Gabor noise in a three.js ShaderMaterial: shaders/lib/gabor.glsl, its parts inlined, under an
// orthographic camera on a full-viewport quad (docs/snippet.md excerpts this file). Serve the
// repository's root and open /examples/threejs/ (index.html); `npm ci` here installs the pinned
// three.js.
// Query options: ?size=WxH (default 512x512), ?center=X,Y (view centre, px, y up); the page's
// title ends as JSON {"ok": ...} and, with ?readback=1, #pixels holds the red channel (RGBA8,
// base64, bottom row first) for the tests.
import * as THREE from "three";

const CUTOFF = 0.05;        // GABOR_CUTOFF of the snippet: r = sqrt(-ln cutoff / pi) / a
const CELL_PERIOD = 65536;  // cells count modulo 2^16
const option = (name, fallback) => new URLSearchParams(location.search).get(name) ?? fallback;

// The host's half of the precision contract (docs/spec.md §2): the view centre, in float64,
// split into an integer cell and a fraction, in cell units.
function anchor(center, radius) {
  const cells = center.map((c) => c / radius);
  const whole = cells.map(Math.floor);
  return { cell: whole.map((w) => ((w % CELL_PERIOD) + CELL_PERIOD) % CELL_PERIOD),
           frac: cells.map((c, i) => c - whole[i]) };
}

// shaders/lib/NAME with each #include "PART" replaced by that file, the first time (as
// `gabor snippet` inlines them): WebGL has no #include
async function glsl(name, seen = new Set()) {
  seen.add(name);
  const lines = (await (await fetch(`../../shaders/lib/${name}`)).text()).split("\n");
  const out = [];
  for (const line of lines) {
    const part = line.match(/^\s*#\s*include\s+"([^"]+)"/);
    out.push(!part ? line : seen.has(part[1]) ? "" : await glsl(part[1], seen));
  }
  return out.join("\n");
}

async function main() {
  const [width, height] = option("size", "512x512").split("x").map(Number);
  const center = option("center", "0,0").split(",").map(Number);
  const canvas = document.getElementById("noise");
  const renderer = new THREE.WebGLRenderer({ canvas, antialias: false,
                                             preserveDrawingBuffer: true });
  renderer.setPixelRatio(1);
  renderer.setSize(width, height, false);
  const scene = new THREE.Scene();
  const camera = new THREE.OrthographicCamera(-1, 1, 1, -1, 0, 1);

  const gabor = await glsl("gabor.glsl");  // shaders/lib/gabor.glsl and its parts
  const a = 0.05;
  const view = anchor(center, Math.sqrt(-Math.log(CUTOFF) / Math.PI) / a);
  const material = new THREE.ShaderMaterial({
    glslVersion: THREE.GLSL3,
    uniforms: {
      K: { value: 1.0 }, a: { value: a }, F0: { value: 0.0625 }, omega0: { value: Math.PI / 4 },
      impulses: { value: 64.0 }, mode: { value: 0 }, seed: { value: 0 },
      sizePx: { value: new THREE.Vector2(width, height) },  // noise px across the quad
      centerCell: { value: new THREE.Vector2(...view.cell) },  // the view centre, split
      centerFrac: { value: new THREE.Vector2(...view.frac) },
    },
    vertexShader: `out vec2 vUv;
      void main() { vUv = uv; gl_Position = projectionMatrix * modelViewMatrix * vec4(position, 1.0); }`,
    fragmentShader: gabor + `
      uniform float K, a, F0, omega0, impulses;
      uniform int mode;
      uniform uint seed;
      uniform vec2 sizePx;
      uniform ivec2 centerCell;
      uniform vec2 centerFrac;
      in vec2 vUv;
      out vec4 fragColor;
      void main() {
          GaborParams g = gaborParams(K, a, F0, omega0, impulses, mode, seed);
          vec2 pixel = (vUv - 0.5) * sizePx;  // px from the view centre, y up
          float N = gaborNoise(centerFrac + pixel / g.radius, centerCell, g);
          float v = clamp(0.5 + 0.5 * N / (3.0 * sqrt(gaborVariance(g))), 0.0, 1.0);
          fragColor = vec4(v, v, v, 1.0);
      }`,
  });
  scene.add(new THREE.Mesh(new THREE.PlaneGeometry(2, 2), material));
  renderer.render(scene, camera);

  const gl = renderer.getContext();
  if (option("readback", "0") === "1") {
    const bytes = new Uint8Array(width * height * 4);
    gl.readPixels(0, 0, width, height, gl.RGBA, gl.UNSIGNED_BYTE, bytes);
    let text = "";
    for (let i = 0; i < bytes.length; i += 4) text += String.fromCharCode(bytes[i]);
    document.getElementById("pixels").textContent = btoa(text);
  }
  return { ok: true, width, height, center, three: THREE.REVISION };
}

function report(result) {
  document.title = JSON.stringify(result);
  document.getElementById("status").textContent = result.ok
    ? `${result.width}×${result.height}, centre ${result.center}, three.js r${result.three}`
    : `error: ${result.error}`;
}

main().then(report).catch((error) => report({ ok: false, error: String(error.message || error) }));
