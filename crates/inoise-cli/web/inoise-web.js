// The WebGPU conformance check of the page `inoise web` writes. Everything it compares with was
// computed by `inoise web` (manifest.json, expected/*.bin): this script only dispatches each
// kernel over the corpora and compares every output with the rule of `inoise check`
// (crates/inoise-cli/src/conformance/compare.rs):
//   exact:   the same bits as the f32 profile, or both zeros of any sign;
//   flushed: else the same (in that sense) as the flush-to-zero mirror; a point with any
//            flushed output counts once in `flushed_points`;
//   else a mismatch, whose ULP distance to the f32 profile is kept (the largest one shown).
// The verdict is worded as the CLI's (report/verdict.rs). The files are little-endian, as is
// every platform WebGPU runs on, so they are read through typed arrays as they are.

const $ = (id) => document.getElementById(id);

// Points a dispatch takes at most: 8 MiB of cell input and 4 MiB of output, far inside
// WebGPU's default limits (128 MiB a storage binding, 256 MiB a buffer); a chunk's
// workgroups are laid out in 2-D, at most 65535 a dimension.
const CHUNK = 1 << 18;
const MAX_GROUPS = 65535;
// The mismatches a row keeps, as the CLI's Tally::KEEP.
const KEEP = 10;

async function fetchBytes(path) {
  const r = await fetch(path);
  if (!r.ok) throw new Error(`${path}: HTTP ${r.status}`);
  return r.arrayBuffer();
}

// Distance in units in the last place, as conformance::ulp_distance (u64::MAX, which a JS
// number rounds to 2^64, for a NaN against a number).
function ulpDistance(a, b, fa, fb) {
  if (Number.isNaN(fa) || Number.isNaN(fb)) return Number.isNaN(fa) && Number.isNaN(fb) ? 0 : 2 ** 64 - 1;
  const key = (bits) => (bits & 0x80000000 ? -(bits & 0x7fffffff) : bits);
  return Math.abs(key(a) - key(b));
}

// Compares `got` (outs floats a point) with the expected bits. `stride`: floats a point in
// `got` (a picture compares output 0 of each point only); returns the tally and, per point,
// 0 exact, 1 flushed, 2 mismatch.
function compare(got, want, ftz, outs, stride = outs) {
  const g = new Uint32Array(got), gf = new Float32Array(got);
  const w = new Uint32Array(want), wf = new Float32Array(want);
  const f = new Uint32Array(ftz), ff = new Float32Array(ftz);
  const points = w.length / outs;
  const t = { values: 0, exact: 0, flushed: 0, flushed_points: 0, max_ulp: 0, mismatches: [] };
  const classes = new Uint8Array(points);
  for (let i = 0; i < points; i++) {
    let flushed = false, bad = false;
    for (let k = 0; k < outs; k++) {
      const j = i * outs + k, q = i * stride + k;
      t.values++;
      if (g[q] === w[j] || (gf[q] === 0 && wf[j] === 0)) {
        t.exact++;
      } else if (g[q] === f[j] || (gf[q] === 0 && ff[j] === 0)) {
        t.flushed++;
        flushed = true;
      } else {
        bad = true;
        const ulp = ulpDistance(g[q], w[j], gf[q], wf[j]);
        t.max_ulp = Math.max(t.max_ulp, ulp);
        if (t.mismatches.length < KEEP) {
          const hex = (v) => '0x' + v.toString(16).padStart(8, '0');
          t.mismatches.push({ index: i, component: k, got: gf[q], got_bits: hex(g[q]),
                              want: wf[j], want_bits: hex(w[j]), ulp });
        }
      }
    }
    if (flushed) t.flushed_points++;
    classes[i] = bad ? 2 : flushed ? 1 : 0;
  }
  return { tally: t, classes };
}

// The CLI's wording (report/verdict.rs, Verdict's Display) for a WGSL row.
function verdict(t, error, caveat) {
  if (error) return `FAIL (${error})`;
  const differ = t.values - t.exact - t.flushed;
  if (differ > 0) return `FAIL (${differ} values differ)`;
  const notes = [caveat];
  if (t.flushed_points > 0) notes.push(`flushes subnormals: ${t.flushed_points} points`);
  return `pass (${notes.join('; ')})`;
}

// Runs kernel `k` (a manifest entry, its pipeline built) over `count` points of `input`:
// the outputs, `k.outputs` floats a point, as an ArrayBuffer.
async function dispatch(device, k, pipeline, input, count, stride, tables) {
  const usage = GPUBufferUsage;
  const outBytes = 4 * k.outputs;
  const result = new Uint8Array(count * outBytes);
  for (let first = 0; first < count; first += CHUNK) {
    const n = Math.min(CHUNK, count - first);
    const inBuf = device.createBuffer({ size: n * stride, usage: usage.STORAGE | usage.COPY_DST });
    device.queue.writeBuffer(inBuf, 0, input, first * stride, n * stride);
    const size = n * outBytes;
    const outBuf = device.createBuffer({ size, usage: usage.STORAGE | usage.COPY_SRC });
    const readBuf = device.createBuffer({ size, usage: usage.MAP_READ | usage.COPY_DST });
    // The push-constant block's bytes, the chunk's count at its offset; 16-byte multiple.
    const uniform = new Uint8Array(Math.ceil(Math.max(k.uniform.length, 4) / 16) * 16);
    uniform.set(k.uniform);
    new DataView(uniform.buffer).setUint32(k.count_offset, n, true);
    const uniBuf = device.createBuffer({ size: uniform.length, usage: usage.UNIFORM | usage.COPY_DST });
    device.queue.writeBuffer(uniBuf, 0, uniform);
    const buffers = { input: inBuf, output: outBuf, tables, uniform: uniBuf };
    const bindGroup = device.createBindGroup({
      layout: pipeline.getBindGroupLayout(0),
      entries: k.bindings.map((b) => ({ binding: b.binding, resource: { buffer: buffers[b.buffer] } })),
    });
    const groups = Math.ceil(n / 64);
    const gx = Math.min(groups, MAX_GROUPS), gy = Math.ceil(groups / gx);
    const encoder = device.createCommandEncoder();
    const pass = encoder.beginComputePass();
    pass.setPipeline(pipeline);
    pass.setBindGroup(0, bindGroup);
    pass.dispatchWorkgroups(gx, gy);
    pass.end();
    encoder.copyBufferToBuffer(outBuf, 0, readBuf, 0, size);
    device.queue.submit([encoder.finish()]);
    await readBuf.mapAsync(GPUMapMode.READ);
    result.set(new Uint8Array(readBuf.getMappedRange()), first * outBytes);
    readBuf.unmap();
    for (const b of [inBuf, outBuf, readBuf, uniBuf]) b.destroy();
  }
  return result.buffer;
}

// Checks one kernel: its row (for the table and the JSON) and its slice (for the picture).
async function checkKernel(device, manifest, k, inputs, tables) {
  const row = { module: k.name, points: k.points, values: 0, exact: 0, max_ulp: 0, flushed_values: 0,
                flushed_points: 0, slice_mismatches: null, time_ms: 0, mismatches: [], error: null };
  let slice = null;
  try {
    const code = await (await fetch(k.wgsl)).text();
    const sliceIn = manifest.inputs[k.slice.input];
    let got, sliceGot;
    // WebGPU reports a validation or memory error to a scope, not by throwing: the scopes
    // are popped whatever happens, so one kernel's error never lands in another's.
    device.pushErrorScope('out-of-memory');
    device.pushErrorScope('validation');
    try {
      const module = device.createShaderModule({ code });
      const pipeline = await device.createComputePipelineAsync({ layout: 'auto', compute: { module, entryPoint: 'main' } });
      const start = performance.now();
      got = await dispatch(device, k, pipeline, inputs[k.input], k.points, k.input_stride, tables);
      row.time_ms = performance.now() - start;
      sliceGot = await dispatch(device, k, pipeline, inputs[k.slice.input], sliceIn.count, sliceIn.stride, tables);
    } finally {
      const errors = [await device.popErrorScope(), await device.popErrorScope()].filter(Boolean);
      if (errors.length > 0) throw new Error(errors.map((e) => e.message).join('; '));
    }
    const [want, ftz, sliceWant, sliceFtz] = await Promise.all(
      [k.expected.f32, k.expected.ftz, k.slice.f32, k.slice.ftz].map(fetchBytes));
    const { tally } = compare(got, want, ftz, k.outputs);
    Object.assign(row, { values: tally.values, exact: tally.exact, max_ulp: tally.max_ulp,
                         flushed_values: tally.flushed, flushed_points: tally.flushed_points,
                         mismatches: tally.mismatches });
    const s = compare(sliceGot, sliceWant, sliceFtz, 1, k.outputs);
    row.slice_mismatches = s.tally.values - s.tally.exact - s.tally.flushed;
    const values = new Float32Array(sliceGot).filter((_, j) => j % k.outputs === 0);
    slice = { values, classes: s.classes };
  } catch (e) {
    row.error = String(e && e.message ? e.message : e).split('\n')[0];
  }
  row.verdict = verdict({ values: row.values, exact: row.exact, flushed: row.flushed_values,
                          flushed_points: row.flushed_points }, row.error, k.caveat);
  row.passed = row.verdict.startsWith('pass');
  return { row, slice };
}

// Draws a slice: the value as grey (-1 black, 1 white), and the difference image.
function draw(slice, width, height) {
  const noise = $('noise').getContext('2d'), diff = $('diff').getContext('2d');
  const a = noise.createImageData(width, height), b = diff.createImageData(width, height);
  for (let i = 0; i < width * height; i++) {
    const v = Math.max(0, Math.min(255, Math.round((slice.values[i] * 0.5 + 0.5) * 255)));
    a.data.set([v, v, v, 255], 4 * i);
    const g = 96 + (v >> 2);
    b.data.set([[g, g, g], [255, 210, 0], [230, 0, 0]][slice.classes[i]].concat(255), 4 * i);
  }
  noise.putImageData(a, 0, 0);
  diff.putImageData(b, 0, 0);
}

function addRow(r) {
  const tr = document.createElement('tr');
  const cells = [r.module, r.points, r.error ? '-' : r.exact, r.error ? '-' : r.max_ulp,
                 r.slice_mismatches === null ? '-' : r.slice_mismatches === 0 ? 'same' : `${r.slice_mismatches} differ`,
                 r.verdict];
  cells.forEach((c, i) => {
    const td = document.createElement('td');
    td.textContent = String(c);
    if (i === cells.length - 1) td.className = `verdict ${r.passed ? 'pass' : 'fail'}`;
    tr.appendChild(td);
  });
  $('table').tBodies[0].appendChild(tr);
}

// Puts the summary in the DOM and POSTs it to ./results (a static host has none: ignored).
function publish(results) {
  const text = JSON.stringify(results, null, 1);
  $('results').textContent = text;
  document.title = `inoise: ${results.webgpu ? `${results.passed} passed, ${results.failed} failed` : 'no WebGPU'}`;
  fetch('./results', { method: 'POST', headers: { 'content-type': 'application/json' }, body: text })
    .catch(() => {});
}

function fatal(message, webgpu) {
  $('status').textContent = message;
  $('status').className = 'error';
  publish({ generator: 'inoise web', webgpu, error: message, modules: [], passed: 0, failed: 0 });
}

async function main() {
  if (!navigator.gpu) {
    return fatal('This browser offers no WebGPU (navigator.gpu is missing: WebGPU is off, or this page is not ' +
                 'a secure context), so nothing can be checked here. Open the page in a browser with WebGPU ' +
                 'enabled, served from https:// or http://localhost.', false);
  }
  const adapter = await navigator.gpu.requestAdapter();
  if (!adapter) {
    return fatal('WebGPU is present but gives no adapter (requestAdapter returned null), so nothing can be ' +
                 'checked here: the GPU may be blocklisted or WebGPU disabled in this browser.', false);
  }
  const info = adapter.info || {};
  const device = await adapter.requestDevice();
  let lost = null;
  device.lost.then((l) => { lost = l.message || l.reason || 'device lost'; });
  const adapterInfo = { vendor: info.vendor || '', architecture: info.architecture || '',
                        device: info.device || '', description: info.description || '' };
  $('device').textContent = 'device: ' + (Object.values(adapterInfo).filter(Boolean).join(', ') || '(the browser names none)');
  const manifest = await (await fetch('manifest.json')).json();
  $('status').textContent = `Checking ${manifest.kernels.length} kernels on ${manifest.inputs.points.count} points ` +
                            `(${manifest.inputs.cells.count} for the cell kernels), seed ${manifest.seed}…`;
  const inputs = {};
  for (const [name, input] of Object.entries(manifest.inputs)) inputs[name] = await fetchBytes(input.file);
  let tables = null;
  const tablesFile = manifest.kernels.map((k) => k.tables).find(Boolean);
  if (tablesFile) {
    const bytes = await fetchBytes(tablesFile);
    tables = device.createBuffer({ size: bytes.byteLength, usage: GPUBufferUsage.STORAGE | GPUBufferUsage.COPY_DST });
    device.queue.writeBuffer(tables, 0, bytes);
  }
  $('table').hidden = false;
  const rows = [], slices = {};
  for (const k of manifest.kernels) {
    const { row, slice } = lost
      ? { row: { module: k.name, points: k.points, error: `device lost: ${lost}` }, slice: null }
      : await checkKernel(device, manifest, k, inputs, tables);
    if (!row.verdict) {
      row.verdict = `FAIL (${row.error})`;
      row.passed = false;
    }
    rows.push(row);
    addRow(row);
    if (slice) slices[k.name] = slice;
  }
  const passed = rows.filter((r) => r.passed).length;
  $('summary').textContent = `${passed} passed, ${rows.length - passed} failed`;
  $('status').textContent = `Done: ${manifest.kernels.length} kernels, seed ${manifest.seed}, ` +
                            `${manifest.points_per_corpus} points a corpus.`;
  // The picture: the first kernel's slice, any other's by the selector.
  const select = $('kernel-select');
  for (const name of Object.keys(slices)) select.add(new Option(name, name));
  if (select.options.length > 0) {
    const show = () => draw(slices[select.value], manifest.slice.width, manifest.slice.height);
    select.onchange = show;
    show();
    $('picture').hidden = false;
  }
  publish({ generator: 'inoise web', webgpu: true, adapter: adapterInfo, seed: manifest.seed,
            points_per_corpus: manifest.points_per_corpus, modules: rows, passed, failed: rows.length - passed });
}

main().catch((e) => fatal(`The check stopped: ${e && e.message ? e.message : e}`, true));
