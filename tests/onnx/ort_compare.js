// Runs an exported actor (spa-cli export --format onnx) under ONNX Runtime (onnxruntime-node)
// on the observations of actor_rows.py and compares with our actor's actions.
// Usage: node ort_compare.js MODEL.onnx ROWS.json [whole]
//   whole: feed every row at once (a shared actor's free 'agents' dimension); else n at a time.
//   The tolerance is the rows' own (actor_rows.py: 1e-6, or twice float32's error on this actor)
const ort = require('onnxruntime-node');
const fs = require('fs');

async function main() {
  const [model, rowsFile, mode] = process.argv.slice(2);
  const d = JSON.parse(fs.readFileSync(rowsFile, 'utf8'));
  const tol = d.tolerance;
  const session = await ort.InferenceSession.create(model);
  if (session.inputNames[0] !== 'observations' || session.outputNames[0] !== 'actions')
    throw new Error(`names: ${session.inputNames} -> ${session.outputNames}`);
  const group = mode === 'whole' ? d.observations.length : d.agents;
  let worst = 0, count = 0;
  for (let r = 0; r < d.observations.length; r += group) {
    const obs = Float32Array.from(d.observations.slice(r, r + group).flat());
    const out = await session.run({observations: new ort.Tensor('float32', obs, [group, d.obs_dim])});
    const got = out.actions;
    if (got.dims[0] !== group || got.dims[1] !== d.act_dim) throw new Error(`output dims ${got.dims}`);
    for (let i = 0; i < group; ++i)
      for (let j = 0; j < d.act_dim; ++j) {
        const diff = Math.abs(got.data[i * d.act_dim + j] - d.actions[r + i][j]);
        if (!(diff <= worst)) worst = diff;  // NaN too
        ++count;
      }
  }
  console.log(`onnxruntime ${require('onnxruntime-node/package.json').version}: ${d.observations.length} observations, ` +
              `${count} action components, max |onnx - ours| = ${worst.toExponential(3)} (tolerance ${tol.toExponential(3)}, ` +
              `float32 error ${d.float32_error.toExponential(3)})`);
  process.exit(worst <= tol ? 0 : 1);
}
main().catch((e) => { console.error(e); process.exit(2); });
