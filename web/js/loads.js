// The list of loads on the bicycle being edited (docs/RIDERS.md): rigid bodies fixed to the rear
// frame or the front frame, sent as the bicycle's "loads" (core/loads/loads_input.h). The
// server combines them into the benchmark parameters; its errors (bicycle.loads[i].mass) are
// shown beside the load they name.

const SHAPES = {
  point: [],
  cuboid: [['a', 'side a [m]', 0.3], ['b', 'side b [m]', 0.2], ['c', 'side c [m]', 0.2]],
  cylinder: [['radius', 'radius [m]', 0.1], ['length', 'length [m]', 0.3]],
};

export class Loads {
  constructor(root, onChange) {
    this.root = root;
    this.onChange = onChange;
    this.items = [];
    this.errors = new Map();  // index -> message
    root.innerHTML = `<h3>Loads</h3><div class="loads-list"></div>
      <div class="row buttons"><button type="button" class="add-load">Add load</button></div>`;
    this.list = root.querySelector('.loads-list');
    root.querySelector('.add-load').addEventListener('click', () => {
      this.items.push({ body: 'rear', shape: 'point', mass: 10, x: 0.2, z: -0.8, a: 0.3, b: 0.2, c: 0.2,
                        radius: 0.1, length: 0.3, axis: 'z' });
      this.render();
      this.onChange();
    });
    this.render();
  }

  // The "loads" of the request, or undefined when there are none.
  json() {
    if (!this.items.length) return undefined;
    return this.items.map((l) => {
      const out = { body: l.body, shape: l.shape, mass: Number(l.mass), position: [Number(l.x), Number(l.z)] };
      if (l.shape === 'cuboid') out.sides = [Number(l.a), Number(l.b), Number(l.c)];
      if (l.shape === 'cylinder') Object.assign(out, { radius: Number(l.radius), length: Number(l.length), axis: l.axis });
      return out;
    });
  }

  clear() {
    this.items = [];
    this.errors.clear();
    this.render();
  }

  // API errors on bicycle.loads...: true when one was shown here.
  showErrors(errors) {
    this.errors.clear();
    for (const e of errors) {
      const m = /^bicycle\.loads(?:\[(\d+)\])?/.exec(e.field || '');
      if (m) this.errors.set(m[1] === undefined ? -1 : Number(m[1]), `${e.field}: ${e.message}`);
    }
    this.render();
    return this.errors.size > 0;
  }

  // A study's value of a load's field ("loads[0].mass", "loads[1].position.x", docs/STUDIES.md):
  // written into the list (without onChange: the caller analyses). False when there is no such load.
  setField(name, value) {
    const m = /^loads\[(\d+)\]\.(mass|position\.x|position\.z)$/.exec(name);
    const l = m && this.items[Number(m[1])];
    if (!l) return false;
    l[{ mass: 'mass', 'position.x': 'x', 'position.z': 'z' }[m[2]]] = value;
    this.render();
    return true;
  }

  render() {
    this.list.innerHTML = '';
    this.items.forEach((l, i) => {
      const row = document.createElement('div');
      row.className = 'load';
      row.dataset.index = String(i);
      const num = (key, label) => `<label>${label} <input type="number" step="any" data-key="${key}" value="${l[key]}"></label>`;
      row.innerHTML = `
        <select data-key="body" aria-label="frame"><option value="rear">rear frame</option><option value="front">front frame</option></select>
        <select data-key="shape" aria-label="shape"><option value="point">point</option><option value="cuboid">cuboid</option><option value="cylinder">cylinder</option></select>
        ${num('mass', 'mass [kg]')} ${num('x', 'x [m]')} ${num('z', 'z [m]')}
        ${SHAPES[l.shape].map(([k, label]) => num(k, label)).join(' ')}
        ${l.shape === 'cylinder' ? '<select data-key="axis" aria-label="axis"><option value="x">along x</option><option value="y">along y</option><option value="z">along z</option></select>' : ''}
        <button type="button" class="remove-load" title="Remove this load">×</button>
        <div class="field-error" role="alert">${this.errors.get(i) || ''}</div>`;
      row.querySelector('[data-key="body"]').value = l.body;
      row.querySelector('[data-key="shape"]').value = l.shape;
      if (l.shape === 'cylinder') row.querySelector('[data-key="axis"]').value = l.axis;
      row.querySelectorAll('[data-key]').forEach((el) => {
        el.addEventListener('change', () => {
          l[el.dataset.key] = el.value;
          if (el.dataset.key === 'shape') this.render();
          this.onChange();
        });
      });
      row.querySelector('.remove-load').addEventListener('click', () => {
        this.items.splice(i, 1);
        this.errors.clear();
        this.render();
        this.onChange();
      });
      this.list.appendChild(row);
    });
    if (this.errors.has(-1)) {
      const e = document.createElement('div');
      e.className = 'field-error';
      e.textContent = this.errors.get(-1);
      this.list.appendChild(e);
    }
  }
}
