// Downloads: the sweep as CSV (the columns of `bikestab sweep --csv`: speed, then re and im of
// each mode, branch 2 of a mode as "weave2"), and any text as a file.

export function sweepCsv(sweep) {
  const cols = sweep.modes.map((m) => `${m.mode}${m.branch > 0 ? m.branch + 1 : ''}`);
  const header = ['speed', ...cols.flatMap((c) => [`${c}_re`, `${c}_im`]), 'stable'];
  const lines = [header.join(',')];
  const cell = (v) => (v === null || v === undefined ? '' : String(v));
  sweep.speeds.forEach((v, i) => {
    const row = [cell(v)];
    for (const m of sweep.modes) row.push(cell(m.re[i]), cell(m.im[i]));
    row.push(sweep.stable ? String(Boolean(sweep.stable[i])) : '');
    lines.push(row.join(','));
  });
  return `${lines.join('\n')}\n`;
}

export function download(fileName, text, type) {
  const url = URL.createObjectURL(new Blob([text], { type }));
  const a = document.createElement('a');
  a.href = url;
  a.download = fileName;
  document.body.append(a);
  a.click();
  a.remove();
  setTimeout(() => URL.revokeObjectURL(url), 10000);
}

export function slug(name) {
  return String(name || 'bicycle').replace(/[^A-Za-z0-9._-]+/g, '-').replace(/^-+|-+$/g, '') || 'bicycle';
}
