// The 26 benchmark parameters (docs/notation.md) grouped the way a designer thinks: the
// geometry first, then the wheels, the rear frame with its rider, the front frame, gravity.
// Every number is kept as the API gave it (a JS double); only the steer-axis tilt is shown in
// degrees, and the stored radians change only when the user edits that field.

export const GROUPS = [
  {
    id: 'geometry',
    title: 'Geometry',
    fields: [
      { name: 'w', label: 'Wheelbase', unit: 'm' },
      { name: 'c', label: 'Trail', unit: 'm' },
      { name: 'lam', label: 'Steer-axis tilt', unit: '°', degrees: true,
        hint: 'from the vertical, positive leaning back (stored in radians)' },
    ],
  },
  {
    id: 'wheels',
    title: 'Wheels',
    fields: [
      { name: 'rR', label: 'Rear radius', unit: 'm' },
      { name: 'mR', label: 'Rear mass', unit: 'kg' },
      { name: 'IRxx', label: 'Rear diametral inertia', unit: 'kg m²' },
      { name: 'IRyy', label: 'Rear spin inertia', unit: 'kg m²' },
      { name: 'rF', label: 'Front radius', unit: 'm' },
      { name: 'mF', label: 'Front mass', unit: 'kg' },
      { name: 'IFxx', label: 'Front diametral inertia', unit: 'kg m²' },
      { name: 'IFyy', label: 'Front spin inertia', unit: 'kg m²' },
    ],
  },
  {
    id: 'rear-frame',
    title: 'Rear frame with rider',
    fields: [
      { name: 'xB', label: 'Mass centre x', unit: 'm' },
      { name: 'zB', label: 'Mass centre z', unit: 'm', hint: 'z points down: negative is above the ground' },
      { name: 'mB', label: 'Mass', unit: 'kg' },
      { name: 'IBxx', label: 'Inertia xx', unit: 'kg m²' },
      { name: 'IByy', label: 'Inertia yy', unit: 'kg m²' },
      { name: 'IBzz', label: 'Inertia zz', unit: 'kg m²' },
      { name: 'IBxz', label: 'Inertia xz', unit: 'kg m²' },
    ],
  },
  {
    id: 'front-frame',
    title: 'Front frame (fork and handlebar)',
    fields: [
      { name: 'xH', label: 'Mass centre x', unit: 'm' },
      { name: 'zH', label: 'Mass centre z', unit: 'm', hint: 'z points down: negative is above the ground' },
      { name: 'mH', label: 'Mass', unit: 'kg' },
      { name: 'IHxx', label: 'Inertia xx', unit: 'kg m²' },
      { name: 'IHyy', label: 'Inertia yy', unit: 'kg m²' },
      { name: 'IHzz', label: 'Inertia zz', unit: 'kg m²' },
      { name: 'IHxz', label: 'Inertia xz', unit: 'kg m²' },
    ],
  },
  {
    id: 'environment',
    title: 'Gravity',
    fields: [{ name: 'g', label: 'Gravity', unit: 'm/s²' }],
  },
];

export const FIELDS = GROUPS.flatMap((g) => g.fields);
export const NAMES = FIELDS.map((f) => f.name);
export const FIELD_BY_NAME = Object.fromEntries(FIELDS.map((f) => [f.name, f]));

const DEG = 180 / Math.PI;

// What the input shows for a stored value: the shortest text that reads back to the same
// double; degrees rounded to 12 significant digits (display only, never written back).
export function displayValue(field, value) {
  if (typeof value !== 'number' || !Number.isFinite(value)) return '';
  if (field.degrees) return String(Number((value * DEG).toPrecision(12)));
  return String(value);
}

// The stored value for what the user typed, or an error message for the field.
export function parseInput(field, text) {
  const t = String(text).trim().replace(/\u2212/g, '-');
  if (t === '') return { error: 'required: enter a number' };
  const x = Number(t);
  if (!Number.isFinite(x)) return { error: `must be a finite number (got "${t}")` };
  return { value: field.degrees ? x / DEG : x };
}

// A parameter name from an API error field: "bicycle.parameters.c", "bicycle.c", "c" -> "c";
// "lambda" is the API's other name for lam. Null when the field is not a parameter.
export function parameterOf(field) {
  if (typeof field !== 'string') return null;
  let f = field.replace(/^bicycle\./, '').replace(/^(parameters|overrides)\./, '');
  if (f === 'lambda') f = 'lam';
  return NAMES.includes(f) ? f : null;
}

// Formats a number for tables: `digits` significant digits, no exponent for ordinary sizes.
export function fmt(x, digits = 6) {
  if (x === null || x === undefined) return '—';
  if (!Number.isFinite(x)) return String(x);
  if (x === 0) return '0';
  const a = Math.abs(x);
  if (a >= 1e-4 && a < 1e7) return String(Number(x.toPrecision(digits)));
  return x.toExponential(digits - 1);
}
