// Import of a BicycleParameters file (<Name>Benchmark.txt or <Name>Measured.txt,
// docs/BICYCLEPARAMETERS.md): the page does not parse it; the server reads it through the same
// input boundary as every bicycle (POST /api/v1/convert), so its errors name the file, the line
// and the rule exactly as the CLI and the API do.
import { postJson } from './api.js';

// The bicycle of the file: {name, parametrisation, parameters, std_dev?}. Throws the API's error.
export async function readBicycleParametersFile(text, fileName) {
  const measured = /Measured\.txt$/i.test(fileName);
  const name = fileName.replace(/(Benchmark|Measured)?\.txt$/i, '') || 'imported';
  const bicycle = {
    name,
    bicycleparameters: { [measured ? 'measured_txt' : 'benchmark_txt']: text, file: fileName },
  };
  const out = await postJson('/api/v1/convert', { bicycle, to: 'benchmark' }, { label: `reading ${fileName}` });
  return { name, parametrisation: 'benchmark', parameters: out.parameters, std_dev: out.std_dev };
}

// The message of a failed import: every broken rule, "file:line: name = value: rule".
export function importErrorText(e) {
  const errors = e && e.problem && Array.isArray(e.problem.errors) ? e.problem.errors : null;
  if (!errors || !errors.length) return String(e && e.message ? e.message : e);
  return errors.map((x) => `${x.field} = ${x.value}: ${x.message}`).join('; ');
}
