// Draws the module's fs_main (gabor snippet --target wgsl) over the canvas with WebGPU.
// The view centre is split in float64 here into the integer cell (mod 65536) and the fraction
// that the module's GaborView block takes (docs/spec.md §2, Precision).

const query = new URLSearchParams(location.search);
const [width, height] = (query.get("size") || "512x512").split("x").map(Number);
const [centerX, centerY] = (query.get("center") || "0,0").split(",").map(Number);
const shader = query.get("shader") || "gabor.wgsl";

// Headless Chromium's --virtual-time-budget ends the page when its own task queue is empty,
// not when the GPU process answers: with readback, keep a timer busy until the result is in
let finished = false;
if (query.get("readback")) {
  const busy = setInterval(() => {
    if (finished) return clearInterval(busy);
    let sum = 0;
    for (let k = 0; k < 3e6; k++) sum += k;
    window.gaborBusy = sum;
  }, 10);
}

function report(result) {
  document.title = JSON.stringify(result);
  finished = true;
}

// an override's default in the module's text (the parameters are override constants)
function overrideValue(code, name) {
  const match = code.match(new RegExp(`override ${name}: \\w+ = ([^;]+);`));
  if (!match) throw new Error(`${shader} declares no override ${name}`);
  return parseFloat(match[1]);
}

// the view block: resolution, the centre's fraction, its integer cell (std140-like, 32 bytes)
function viewBlock(code) {
  const radius = Math.sqrt(-Math.log(0.05) / Math.PI) / overrideValue(code, "GABOR_A");
  const cells = [centerX / radius, centerY / radius];
  const whole = cells.map(Math.floor);
  const data = new ArrayBuffer(32);
  new Float32Array(data, 0, 4).set([width, height, cells[0] - whole[0], cells[1] - whole[1]]);
  new Int32Array(data, 16, 2).set(whole.map((w) => ((w % 65536) + 65536) % 65536));
  return data;
}

async function main() {
  if (!navigator.gpu) throw new Error("this browser has no WebGPU (navigator.gpu)");
  const adapter = await navigator.gpu.requestAdapter();
  if (!adapter) throw new Error("no WebGPU adapter");
  const device = await adapter.requestDevice();
  const response = await fetch(shader);
  if (!response.ok) {
    throw new Error(`${shader}: ${response.status}; make it with ` +
                    "`gabor snippet --target wgsl --out gabor.wgsl`");
  }
  const code = await response.text();
  const module = device.createShaderModule({ code });
  const info = await module.getCompilationInfo();
  const errors = info.messages.filter((m) => m.type === "error");
  if (errors.length) {
    throw new Error(errors.map((m) => `${shader}:${m.lineNum}: ${m.message}`).join("; "));
  }
  const view = device.createBuffer({ size: 32, usage: GPUBufferUsage.UNIFORM |
                                                     GPUBufferUsage.COPY_DST });
  device.queue.writeBuffer(view, 0, viewBlock(code));

  const draw = (format, target) => {
    const pipeline = device.createRenderPipeline({
      layout: "auto",
      vertex: { module, entryPoint: "vs_main" },
      fragment: { module, entryPoint: "fs_main", targets: [{ format }] },
    });
    const group = device.createBindGroup({ layout: pipeline.getBindGroupLayout(0),
                                           entries: [{ binding: 0, resource: { buffer: view } }] });
    const encoder = device.createCommandEncoder();
    const pass = encoder.beginRenderPass({ colorAttachments: [{ view: target.createView(),
      loadOp: "clear", storeOp: "store", clearValue: [0, 0, 0, 1] }] });
    pass.setPipeline(pipeline);
    pass.setBindGroup(0, group);
    pass.draw(3);
    pass.end();
    return encoder;
  };

  const result = { ok: true, width, height,
                   adapter: [adapter.info?.vendor, adapter.info?.architecture,
                             adapter.info?.description].filter(Boolean).join(" ") };
  if (query.get("readback")) {
    const texture = device.createTexture({ size: [width, height], format: "rgba32float",
      usage: GPUTextureUsage.RENDER_ATTACHMENT | GPUTextureUsage.COPY_SRC });
    const rowBytes = Math.ceil((width * 16) / 256) * 256;
    const buffer = device.createBuffer({ size: rowBytes * height,
      usage: GPUBufferUsage.COPY_DST | GPUBufferUsage.MAP_READ });
    const encoder = draw("rgba32float", texture);
    encoder.copyTextureToBuffer({ texture }, { buffer, bytesPerRow: rowBytes },
                                [width, height]);
    device.queue.submit([encoder.finish()]);
    await buffer.mapAsync(GPUMapMode.READ);
    const rows = new Uint8Array(buffer.getMappedRange());
    const red = new Float32Array(width * height);
    for (let j = 0; j < height; j++) {
      const row = new Float32Array(rows.buffer, j * rowBytes, width * 4);
      for (let i = 0; i < width; i++) red[j * width + i] = row[4 * i];
    }
    const bytes = new Uint8Array(red.buffer);
    let binary = "";
    for (let k = 0; k < bytes.length; k++) binary += String.fromCharCode(bytes[k]);
    document.getElementById("values").textContent = btoa(binary);
  }
  report(result);
  // the canvas last: headless browsers without a display may fail to present it
  const canvas = document.getElementById("view");
  canvas.width = width;
  canvas.height = height;
  const context = canvas.getContext("webgpu");
  const format = navigator.gpu.getPreferredCanvasFormat();
  context.configure({ device, format, alphaMode: "opaque" });
  device.queue.submit([draw(format, context.getCurrentTexture()).finish()]);

}

main().catch((error) => report({ ok: false, error: String(error.message || error) }));
