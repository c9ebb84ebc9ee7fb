// The agent–environment loop by hand (Parts 1 and 3): the student picks each action, or lets a
// policy pick, and sees after every step what `step` returned — observation, reward, terminated,
// truncated, info — and the return so far. Mounted on `<div class="widget stepper" data-env
// data-seed data-show-spaces>` placeholders (see src/course/widget.rs). Every number comes from an
// env session on the server (src/web/sessions.rs); this page only shows it.
//
// Also the home of what the ROS 2 widget shares: the session client, the policy options and the
// compact JSON printer.

import { api, ApiError, envInfo, finishedJobs, widgetId } from './api.js';
import { el, errorContent, fmt, playLabel, policyName, sleep } from './ui.js';
import { EnvView } from './robot.js';
import { appliedRule, appliedText, bound, dec, describeAction, goalFromState, shortAction, viewOf } from './env-layout.js';

// ---- Sessions ---------------------------------------------------------------------------------

/**
 * One env session on the server. A session that has expired (30 minutes unused) or given way to
 * the owner's newer ones is opened again transparently; the answer then has `reopened: true`.
 */
export class EnvSession {
  constructor(envId, { ros2 = false } = {}) {
    this.envId = envId;
    this.ros2 = ros2;
    this.id = null;
    this.seed = 0;
    // Best effort: a session left open costs the server a little memory until it expires.
    this.onPageHide = () => this.close();
    window.addEventListener('pagehide', this.onPageHide);
  }

  async open(seed) {
    const view = await api(`/api/envs/${encodeURIComponent(this.envId)}/sessions`, {
      method: 'POST',
      body: { seed, ros2: this.ros2 },
    });
    return this.keep(view);
  }

  keep(view) {
    this.id = view.id;
    this.seed = view.seed;
    return view;
  }

  /** `body`: `{action}`, `{policy}` or `{policy: "trained", job}`. */
  async step(body) {
    try {
      return this.keep(await api(`/api/sessions/${this.id}/step`, { method: 'POST', body }));
    } catch (error) {
      if (!isGone(error)) throw error;
      return { ...(await this.open(this.seed)), reopened: true };
    }
  }

  /** A new episode: `seed`, or the current one + 1 when undefined. */
  async reset(seed) {
    const body = seed === undefined ? {} : { seed };
    try {
      return this.keep(await api(`/api/sessions/${this.id}/reset`, { method: 'POST', body }));
    } catch (error) {
      if (!isGone(error)) throw error;
      return { ...(await this.open(seed ?? this.seed + 1)), reopened: true };
    }
  }

  close() {
    if (this.id === null) return;
    const id = this.id;
    this.id = null;
    // sendBeacon can only POST; keepalive lets the DELETE outlive the page.
    fetch(`/api/sessions/${id}`, { method: 'DELETE', keepalive: true }).catch(() => {});
  }
}

const isGone = (error) => error instanceof ApiError && error.code === 'session_not_found';

// ---- Policies ---------------------------------------------------------------------------------


/** `<option>`s for a policy select: `names` (baselines), then an optgroup of trained jobs. */
export function policyOptions(names, jobs) {
  const options = names.map((name) => el('option', { value: name, text: policyName(name) }));
  if (jobs.length) {
    options.push(
      el(
        'optgroup',
        { label: 'Meus modelos treinados' },
        jobs.map((j) =>
          el('option', { value: `job:${j.id}`, text: `treino #${j.id} (${fmt.compact(j.num_timesteps)} passos)` }),
        ),
      ),
    );
  }
  return options;
}

/** The step request for a select value. */
export const policyBody = (value) =>
  value.startsWith('job:') ? { policy: 'trained', job: Number(value.slice(4)) } : { policy: value };

// ---- Wording ----------------------------------------------------------------------------------

const deg = (rad) => (rad * 180) / Math.PI;

/** Why the episode ended (the env's own words, from the server), or null while it goes on. */
export function endReason(view) {
  if (!view.terminated && !view.truncated) return null;
  const flags = [view.terminated && 'terminated = true', view.truncated && 'truncated = true'].filter(Boolean).join(', ');
  return view.end_reason ? `${flags}: ${view.end_reason}` : flags;
}

/** `Discrete(2)`, `Box(-1, 1, (2,), float32)`: the space as Gymnasium prints it. */
export function spaceRepr(s) {
  if (s.type === 'Discrete') return `Discrete(${s.n})`;
  const shape = `(${s.shape.join(', ')}${s.shape.length === 1 ? ',' : ''})`;
  const same = (xs) => xs.every((x) => x === xs[0]);
  const js = (x, sign) => (x === null || Math.abs(x) >= 3.4e38 ? `${sign}inf` : String(Number(x.toPrecision(6))));
  const low = same(s.low) ? js(s.low[0], '-') : `[${s.low.map((x) => js(x, '-')).join(', ')}]`;
  const high = same(s.high) ? js(s.high[0], '') : `[${s.high.map((x) => js(x, '')).join(', ')}]`;
  return `Box(${low}, ${high}, ${shape}, float32)`;
}

// ---- JSON, compact and rounded -----------------------------------------------------------------

const roundNumber = (x, digits) => {
  if (!Number.isFinite(x) || Number.isInteger(x)) return x;
  const r = Number(x.toFixed(digits));
  return Object.is(r, -0) ? 0 : r;
};

/**
 * Pretty JSON with numbers rounded to `digits` decimals, arrays of plain values on one line (a
 * long array of one repeated value elided, with a comment saying so), and `comments[key]` after a
 * key's value as a `// …` note.
 */
export function prettyJson(value, { digits = 3, indent = '  ', comments = {} } = {}) {
  const write = (v, pad) => {
    if (v === null || typeof v !== 'object') return JSON.stringify(typeof v === 'number' ? roundNumber(v, digits) : v);
    const inner = pad + indent;
    if (Array.isArray(v)) {
      if (!v.length) return '[]';
      if (v.every((x) => x === null || typeof x !== 'object')) {
        const items = v.map((x) => write(x, inner));
        if (v.length > 8 && items.every((x) => x === items[0])) {
          return `[${items.slice(0, 3).join(', ')}, …]  // ${v.length} × ${items[0]}`;
        }
        return `[${items.join(', ')}]`;
      }
      return `[\n${v.map((x) => inner + write(x, inner)).join(',\n')}\n${pad}]`;
    }
    const entries = Object.entries(v);
    if (!entries.length) return '{}';
    // A small flat object (a stamp, a point, a vector) reads best on one line.
    if (entries.every(([k, x]) => (x === null || typeof x !== 'object') && !comments[k])) {
      const line = `{ ${entries.map(([k, x]) => `${JSON.stringify(k)}: ${write(x, inner)}`).join(', ')} }`;
      if (line.length <= 56) return line;
    }
    const lines = entries.map(([k, x], i) => {
      const comma = i < entries.length - 1 ? ',' : '';
      const lines = `${inner}${JSON.stringify(k)}: ${write(x, inner)}`.split('\n');
      // The comma goes after the value, before a comment the value's last line may end with.
      const last = lines.length - 1;
      const cut = lines[last].indexOf('  // ');
      let note = cut >= 0 ? lines[last].slice(cut + 5) : '';
      lines[last] = (cut >= 0 ? lines[last].slice(0, cut) : lines[last]) + comma;
      if (comments[k] && last === 0) note = note ? `${comments[k]}; ${note}` : comments[k];
      else if (comments[k]) lines[0] += `  // ${comments[k]}`;
      if (note) lines[last] += `  // ${note}`;
      return lines.join('\n');
    });
    return `{\n${lines.join('\n')}\n${pad}}`;
  };
  return write(value, '');
}


/** A value as Python prints it (numbers to 4 decimals); `array` for a float32 observation. */
function pyRepr(v, array = false) {
  if (v === null || v === undefined) return 'None';
  if (typeof v === 'boolean') return v ? 'True' : 'False';
  if (typeof v === 'number') return String(roundNumber(v, 4));
  if (Array.isArray(v)) {
    const list = `[${v.map((x) => pyRepr(x)).join(', ')}]`;
    return array ? `array(${list}, dtype=float32)` : list;
  }
  if (typeof v === 'object') return `{${Object.entries(v).map(([k, x]) => `'${k}': ${pyRepr(x)}`).join(', ')}}`;
  return `'${v}'`;
}

/** Draws a session's state on an EnvView, with our own caption (EnvView's speaks of training). */
export function showFrame(envView, episode, view, caption) {
  envView.push({ num_timesteps: 0, episode, step: view.step, state: view.state }, caption);
}

// ---- The widget -------------------------------------------------------------------------------

const TRACE_ROWS = 20;
const PLAY_HZ = 15;

/** The robot's buttons: label, action, keyboard shortcut. */
const ROBOT_MOVES = [
  { key: 'ArrowUp', icon: '↑', label: 'frente', action: [1, 0], slot: 'up' },
  { key: 'ArrowLeft', icon: '↶', label: 'girar à esquerda', action: [0.3, 1], slot: 'left' },
  { key: null, icon: '■', label: 'parar', action: [0, 0], slot: 'stop' },
  { key: 'ArrowRight', icon: '↷', label: 'girar à direita', action: [0.3, -1], slot: 'right' },
  { key: 'ArrowDown', icon: '↓', label: 'ré', action: [-1, 0], slot: 'down' },
];

let mounted = 0;

export async function mount(root) {
  const env = await envInfo(root.dataset.env);
  const seed = Number.parseInt(root.dataset.seed ?? '', 10);
  const stepper = new Stepper(root, env, {
    seed: Number.isFinite(seed) && seed >= 0 ? seed : Math.floor(Math.random() * 1000),
    showSpaces: root.dataset.showSpaces === 'true',
    uid: `st${mounted++}`,
    widget: widgetId(root),
  });
  await stepper.start();
}

class Stepper {
  constructor(root, env, { seed, showSpaces, uid, widget }) {
    this.root = root;
    this.env = env;
    this.widget = widget;
    this.firstSeed = seed;
    this.showSpaces = showSpaces;
    this.uid = uid;
    this.session = new EnvSession(env.id);
    this.view = null;
    this.episode = 0;
    this.rows = [];
    this.lastReset = null;
    this.lastStep = null;
    this.pending = null;
    this.playing = false;
    this.build();
  }

  async start() {
    const [view, jobs] = await Promise.all([this.session.open(this.firstSeed), finishedJobs(this.env.id)]);
    this.policySelect.append(...policyOptions(this.env.baselines, jobs));
    // The agent trained here before a reload is the one to watch again.
    const quick = this.widget ? jobs.find((j) => j.widget === this.widget) : null;
    if (quick) this.policySelect.value = `job:${quick.id}`;
    this.show(view, { reset: true });
    this.root.dataset.sessionId = String(view.id);
  }

  // ---- Building ----

  build() {
    const env = this.env;
    const id = (name) => `${this.uid}-${name}`;
    // An env with nothing to draw (a student's whole-env script) shows its numbers only.
    const figure = el('div', { class: 'st-figure', hidden: viewOf(env) === 'none' });
    this.envView = new EnvView(figure, { env });

    // Manual actions.
    this.actionButtons = [];
    let manual;
    const actions = env.layout.action;
    if (actions.type === 'Discrete' && actions.choices.length === 2) {
      // Two choices read as a push to each side, with the arrow keys.
      const left = this.actionButton(`← ${actions.choices[0]} (0)`, 0, 'ArrowLeft');
      const right = this.actionButton(`${actions.choices[1]} (1) →`, 1, 'ArrowRight');
      manual = el('div', { class: 'st-cart-buttons' }, left, right);
      this.hint = 'Atalhos: com o foco no widget (clique no desenho), ← escolhe a ação 0 e → a ação 1.';
    } else if (actions.type === 'Discrete') {
      manual = el(
        'div',
        { class: 'st-cart-buttons' },
        actions.choices.map((label, a) => this.actionButton(`${a}: ${label}`, a, null)),
      );
      this.hint = '';
    } else {
      this.actionComponents = actions.components;
      const pad = el(
        'div',
        { class: 'st-pad', role: 'group', 'aria-label': 'Ações prontas' },
        ROBOT_MOVES.map((m) => {
          const b = this.actionButton(
            el('span', {}, el('span', { 'aria-hidden': 'true', text: `${m.icon} ` }), m.label),
            m.action,
            m.key,
            `a = [${m.action.join('; ')}]`,
          );
          b.classList.add(`st-pad-${m.slot}`);
          b.addEventListener('click', () => this.setSliders(m.action));
          return b;
        }),
      );
      this.sliders = [0, 1].map((i) => {
        const input = el('input', {
          type: 'range',
          id: id(`a${i}`),
          min: -1,
          max: 1,
          step: 0.05,
          value: 0,
          'aria-describedby': id(`a${i}-out`),
        });
        const out = el('output', { id: id(`a${i}-out`), for: id(`a${i}`), class: 'st-slider-out' });
        input.addEventListener('input', () => this.updateSliderText());
        return { input, out };
      });
      this.applyButton = el('button', {
        type: 'button',
        text: 'aplicar',
        dataset: { action: 'apply' },
        onclick: () => this.manualStep(this.sliders.map((s) => Number(s.input.value))),
      });
      this.actionButtons.push(this.applyButton);
      const sliderField = (i, label) =>
        el('div', { class: 'st-slider' }, el('label', { for: id(`a${i}`), text: label }), this.sliders[i].input, this.sliders[i].out);
      manual = el(
        'div',
        { class: 'st-robot-actions' },
        pad,
        el(
          'div',
          { class: 'st-sliders' },
          actions.components.map((c, i) => sliderField(i, `${c.symbol} (${c.label})`)),
          this.applyButton,
        ),
      );
      this.updateSliderText();
      this.hint = 'Atalhos: com o foco no widget (clique no desenho), ↑ frente, ↓ ré, ← e → giram.';
    }

    // Episode and policy controls.
    this.newButton = el('button', { type: 'button', text: 'Novo episódio', dataset: { action: 'new-episode' }, onclick: () => this.reset(undefined) });
    this.sameButton = el('button', { type: 'button', text: 'Mesmo início', dataset: { action: 'same-start' }, onclick: () => this.reset(this.view?.seed) });
    this.policySelect = el('select', { id: id('policy'), name: 'policy' });
    this.trainer = new QuickTrainer(this.env, this.widget, (job) => {
      this.policySelect.append(...policyOptions([], [job]));
      this.policySelect.value = `job:${job.id}`;
    });
    this.policyStepButton = el('button', { type: 'button', text: '1 passo', dataset: { action: 'policy-step', start: '' }, onclick: () => this.policyStep() });
    this.playButton = el('button', { type: 'button', class: 'primary', dataset: { action: 'play' }, onclick: () => this.togglePlay() }, playLabel(false, 'rodar episódio'));

    // Readout.
    this.summary = el('p', { class: 'st-summary' });
    this.ending = el('p', { class: 'st-ending', hidden: true });
    this.obsBox = el('div', { class: 'st-obs' });
    this.readout = el(
      'section',
      { class: 'st-readout', 'aria-live': 'polite', 'aria-label': 'Resultado do último passo' },
      this.summary,
      this.ending,
      this.obsBox,
    );
    this.error = el('p', { class: 'form-error', role: 'alert', hidden: true });

    // The episode's trace.
    this.traceCaption = el('caption', {});
    this.traceBody = el('tbody', {});
    this.traceWrap = el(
      'div',
      { class: 'st-trace-wrap', tabindex: 0, role: 'region', 'aria-labelledby': id('trace-title') },
      el(
        'table',
        { class: 'st-trace' },
        this.traceCaption,
        el(
          'thead',
          {},
          el('tr', {}, el('th', { scope: 'col', class: 'num', text: 't' }), el('th', { scope: 'col', text: 'ação' }), el('th', { scope: 'col', class: 'num', text: 'recompensa' }), el('th', { scope: 'col', class: 'num', text: 'retorno' })),
        ),
        this.traceBody,
      ),
    );
    this.traceCaption.id = id('trace-title');

    const controls = el(
      'div',
      { class: 'st-controls' },
      el('fieldset', { class: 'st-group' }, el('legend', { text: 'Você escolhe a ação' }), manual, this.hint ? el('p', { class: 'field-help', text: this.hint }) : null),
      el(
        'fieldset',
        { class: 'st-group' },
        el('legend', { text: 'Deixar a política agir' }),
        el('div', { class: 'st-policy' }, el('label', { for: id('policy'), text: 'Política' }), this.policySelect),
        el('div', { class: 'st-buttons' }, this.policyStepButton, this.playButton),
        this.trainer.node,
      ),
      el('div', { class: 'st-buttons st-episode' }, this.newButton, this.sameButton),
      this.error,
      this.traceWrap,
    );

    const main = el('div', { class: 'st-main' }, el('div', { class: 'st-left' }, figure, this.readout), controls);
    this.root.replaceChildren(main);
    if (this.showSpaces) this.root.append(this.buildSpaces());

    this.root.addEventListener('keydown', (e) => this.onKey(e));
  }

  actionButton(label, action, key, title) {
    const b = el('button', {
      type: 'button',
      class: 'st-action',
      title,
      'aria-keyshortcuts': key || undefined,
      dataset: { act: JSON.stringify(action) },
      onclick: () => this.manualStep(action),
    });
    b.append(label);
    this.actionButtons.push(b);
    if (key) (this.keys ??= new Map()).set(key, action);
    return b;
  }

  setSliders(action) {
    if (!this.sliders) return;
    this.sliders.forEach((s, i) => {
      s.input.value = String(action[i]);
    });
    this.updateSliderText();
  }

  updateSliderText() {
    this.sliders.forEach((s, i) => {
      s.out.textContent = appliedText(this.actionComponents[i], Number(s.input.value));
    });
  }

  buildSpaces() {
    const env = this.env;
    const obs = env.observation_space;
    const act = env.action_space;
    const rows = [];
    for (const group of env.layout.observation) {
      const first = group.components[0];
      const rays = group.components.every((c) => c.reading === 'ray');
      if (rays) {
        // A scan is one row: its rays share their meaning and their bounds.
        const last = group.components[group.components.length - 1];
        rows.push(
          el(
            'tr',
            {},
            el('td', { class: 'num', text: `${first.index}–${last.index}` }),
            el('td', {}, group.title),
            el('td', { class: 'num', text: bound(first.low, -1) }),
            el('td', { class: 'num', text: bound(first.high, 1) }),
          ),
        );
        continue;
      }
      for (const c of group.components) {
        rows.push(
          el(
            'tr',
            {},
            el('td', { class: 'num', text: String(c.index) }),
            el('td', {}, el('code', { text: c.symbol }), ` ${c.label}${c.unit ? ` (${c.unit})` : ''}`),
            el('td', { class: 'num', text: bound(c.low, -1) }),
            el('td', { class: 'num', text: bound(c.high, 1) }),
          ),
        );
      }
    }
    const obsTable = el(
      'div',
      { class: 'table-wrap' },
      el(
        'table',
        { class: 'st-space-table' },
        el('thead', {}, el('tr', {}, el('th', { class: 'num', text: 'índice' }), el('th', { text: 'componente' }), el('th', { class: 'num', text: 'low' }), el('th', { class: 'num', text: 'high' }))),
        el('tbody', {}, rows),
      ),
    );
    const actions = env.layout.action;
    const actItems =
      actions.type === 'Discrete'
        ? actions.choices.map((label, i) => el('li', {}, el('code', { text: String(i) }), `: ${label}`))
        : actions.components.map((c) => el('li', {}, el('code', { text: c.symbol }), ` de ${bound(c.low, -1)} a ${bound(c.high, 1)}: ${appliedRule(c)}`));
    const shape = obs.type === 'Box' ? `forma (${obs.shape.join(', ')}${obs.shape.length === 1 ? ',' : ''}), float32` : `${obs.n} valores`;

    this.resetJson = el('pre', { class: 'st-json', tabindex: 0, 'aria-label': 'O que reset devolveu' });
    this.stepJson = el('pre', { class: 'st-json', tabindex: 0, 'aria-label': 'O que step devolveu' });
    this.rawJson = el('pre', { class: 'st-json', tabindex: 0, 'aria-label': 'A última resposta da API' });
    this.stepJson.textContent = '# ainda nenhum passo: escolha uma ação';

    return el(
      'section',
      { class: 'st-spaces', 'aria-label': 'Espaços e o que reset e step devolvem' },
      el('h3', { text: 'Os espaços do ambiente' }),
      el(
        'div',
        { class: 'st-spaces-grid' },
        el(
          'div',
          {},
          el('h4', {}, el('code', { text: 'observation_space' })),
          el('p', {}, el('code', { text: spaceRepr(obs) })),
          el('p', { class: 'field-help', text: `${obs.type}, ${shape}: cada observação é um vetor com estes componentes, cada um entre low e high.` }),
          obsTable,
          el('h4', {}, el('code', { text: 'action_space' })),
          el('p', {}, el('code', { text: spaceRepr(act) })),
          el(
            'p',
            { class: 'field-help' },
            act.type === 'Discrete'
              ? `Discrete: a ação é um inteiro de 0 a ${act.n - 1}.`
              : `Box, forma (${act.shape.join(', ')}${act.shape.length === 1 ? ',' : ''}): a ação é um vetor de números reais; fora de [-1, 1] ela é recortada.`,
          ),
          el('ul', { class: 'st-action-list' }, actItems),
          el('p', { class: 'field-help', text: `Um episódio é truncado depois de ${fmt.int(env.max_episode_steps)} passos (o TimeLimit do registro).` }),
        ),
        el(
          'div',
          {},
          el('h4', {}, el('code', { text: 'obs, info = env.reset(seed=…)' })),
          el('p', { class: 'field-help', text: 'reset devolve uma tupla de 2: a observação inicial e o dicionário info. Último reset:' }),
          this.resetJson,
          el('h4', {}, el('code', { text: 'obs, reward, terminated, truncated, info = env.step(action)' })),
          el(
            'ul',
            { class: 'st-tuple-help field-help' },
            el('li', {}, el('code', { text: 'obs' }), ': a nova observação, depois da ação;'),
            el('li', {}, el('code', { text: 'reward' }), ': a recompensa deste passo (um número);'),
            el('li', {}, el('code', { text: 'terminated' }), ': o episódio acabou por uma regra do próprio problema (objetivo, colisão, haste caiu);'),
            el('li', {}, el('code', { text: 'truncated' }), ': o episódio foi cortado de fora, pelo limite de passos;'),
            el('li', {}, el('code', { text: 'info' }), ': um dicionário com dados extras, que o agente não usa para decidir.'),
          ),
          el('p', { class: 'field-help', text: 'Nesta ordem, sempre. Último step:' }),
          this.stepJson,
          el('details', { class: 'st-raw' }, el('summary', { text: 'A resposta completa da API (JSON)' }), this.rawJson),
        ),
      ),
    );
  }

  // ---- Acting ----

  onKey(event) {
    if (!this.keys || event.altKey || event.ctrlKey || event.metaKey || event.shiftKey) return;
    if (event.target.closest('input, select, textarea')) return;
    const action = this.keys.get(event.key);
    if (action === undefined) return;
    event.preventDefault();
    this.setSliders(Array.isArray(action) ? action : []);
    this.manualStep(action);
  }

  manualStep(action) {
    if (this.playing || this.over) return;
    this.request(() => this.session.step({ action }));
  }

  policyStep() {
    if (this.playing || this.over) return;
    this.request(() => this.session.step(policyBody(this.policySelect.value)));
  }

  async reset(seed) {
    this.playing = false;
    await this.pending;
    await this.request(() => this.session.reset(seed), { reset: true, force: true });
  }

  async togglePlay() {
    if (this.playing) {
      this.playing = false;
      this.updateControls();
      return;
    }
    if (this.over) await this.reset(undefined);
    await this.pending;
    this.playing = true;
    this.readout.setAttribute('aria-live', 'off');
    this.updateControls();
    const body = policyBody(this.policySelect.value);
    while (this.playing && !this.over) {
      const t0 = performance.now();
      const ok = await this.request(() => this.session.step(body), { force: true });
      if (!ok) break;
      const wait = 1000 / PLAY_HZ - (performance.now() - t0);
      if (wait > 0) await sleep(wait);
    }
    this.playing = false;
    this.readout.setAttribute('aria-live', 'polite');
    // Say where it stopped once, now that the readout is live again.
    if (this.view) this.renderReadout(this.view);
    this.updateControls();
  }

  /** Runs one request at a time (a click while one is pending is dropped); true on success. */
  async request(fn, { reset = false, force = false } = {}) {
    if (this.pending && !force) return false;
    let ok = false;
    this.pending = (async () => {
      try {
        const view = await fn();
        this.hideError();
        this.show(view, { reset: reset || view.reopened });
        if (view.reopened) this.showNote('A sessão do ambiente tinha expirado; abrimos outra e o episódio recomeçou.');
        ok = true;
      } catch (error) {
        this.showError(error);
      }
    })();
    await this.pending;
    this.pending = null;
    return ok;
  }

  get over() {
    return Boolean(this.view && (this.view.terminated || this.view.truncated));
  }

  // ---- Showing ----

  show(view, { reset = false } = {}) {
    this.view = view;
    if (reset) {
      this.episode += 1;
      this.rows = [];
      this.lastReset = view;
      this.lastStep = null;
    } else {
      this.lastStep = view;
    }
    this.rows.push({ step: view.step, action: view.action, reward: view.reward, return: view.return });
    if (this.rows.length > TRACE_ROWS + 1) this.rows.shift();
    this.root.dataset.step = String(view.step);
    this.root.dataset.over = String(this.over);
    // The loop has run once a step came back from the server (what the lesson tests wait for).
    if (view.step > 0) this.root.dataset.started = 'true';
    showFrame(this.envView, this.episode, view, `Episódio ${this.episode} (semente ${view.seed}) · passo ${view.step} · retorno ${dec(view.return, 3)}`);
    // While a policy plays, the readout is quiet for screen readers (15 updates a second).
    this.renderReadout(view);
    this.renderTrace();
    if (this.showSpaces) this.renderSpaces(view);
    this.updateControls();
  }

  renderReadout(view) {
    const env = this.env;
    const parts = [`t = ${view.step}`];
    if (view.action !== null && view.action !== undefined) {
      parts.push(`ação: ${describeAction(view.action, env)}`);
      parts.push(`recompensa: ${dec(view.reward, 4)}`);
    } else {
      parts.push('depois do reset (ainda sem ação)');
    }
    parts.push(`retorno: ${dec(view.return, 3)}`);
    this.summary.replaceChildren(
      ...parts.flatMap((p, i) => [el('span', { class: 'st-sep', 'aria-hidden': 'true', text: ' · ' }), el('span', { text: p })]).slice(1),
    );
    const reason = endReason(view);
    this.ending.hidden = !reason;
    this.ending.textContent = reason ? `Fim do episódio: ${reason}. Clique em “Novo episódio” ou “Mesmo início”.` : '';
    this.ending.classList.toggle('good', Boolean(view.info?.is_success));
    // The time running out is news, not a mistake.
    this.ending.classList.toggle('info', Boolean(view.truncated && !view.terminated));
    this.renderObservation(view);
  }

  renderObservation(view) {
    const obs = view.observation;
    const state = view.state;
    const groups = this.env.layout.observation.map((group) => {
      const title = el('p', { class: 'st-obs-title', text: group.title });
      const note = group.note ? el('p', { class: 'field-help', text: group.note }) : null;
      if (group.components.every((c) => c.reading === 'ray')) {
        // The scan in metres is the render state's (the LaserScan), the bars are the observation.
        const ranges = state?.lidar?.ranges ?? [];
        return el(
          'div',
          { class: 'st-obs-group' },
          title,
          el(
            'ol',
            { class: 'st-lidar', start: 0 },
            group.components.map((c, i) => {
              const v = obs[c.index];
              const metres = Number.isFinite(ranges[i]) ? ` — o raio mede ${fmt.num(ranges[i], 2)} m` : '';
              return el(
                'li',
                { style: `--v:${Math.max(0, Math.min(1, v))}`, title: `${c.label}: ${fmt.num(v, 2)}${metres}`, dataset: { index: c.index } },
                el('span', { class: 'sr-only', text: `${c.label}: ` }),
                fmt.num(v, 2),
              );
            }),
          ),
          note,
        );
      }
      const rows = group.components.map((c) => {
        const v = obs[c.index];
        const extra = c.reading === 'angle' ? ` (${dec(deg(v), 1)}°)` : '';
        return el(
          'div',
          { class: 'st-obs-row', dataset: { index: c.index } },
          el('dt', {}, el('code', { text: c.symbol }), ` ${c.label}`),
          el('dd', { text: `${dec(v, 4)}${c.unit ? ` ${c.unit}` : ''}${extra}` }),
        );
      });
      return el('div', { class: 'st-obs-group' }, title, el('dl', {}, rows), note);
    });
    // Where the goal is, in metres and degrees, from the render state the canvas draws.
    const goal = viewOf(this.env) === 'robot' ? goalFromState(state) : null;
    const where = goal
      ? el('p', { class: 'st-obs-derived' }, el('strong', { text: 'ou seja: ' }), `o objetivo está a ${dec(goal.d, 2)} m, ${dec(deg(goal.e), 1)}° da frente do robô (positivo: à esquerda).`)
      : null;
    const info = Object.entries(view.info || {});
    const infoText = info.length ? info.map(([k, v]) => `${k} = ${typeof v === 'number' ? dec(v, 4) : v}`).join(', ') : '{} (vazio)';
    this.obsBox.replaceChildren(
      el('p', { class: 'st-obs-head' }, 'Observação ', el('code', { text: 'obs' }), ` (${obs.length} números):`),
      ...groups,
      ...(where ? [where] : []),
      el('p', { class: 'st-info' }, el('code', { text: 'info' }), `: ${infoText}`),
    );
  }

  renderTrace() {
    const shown = this.rows.slice(-TRACE_ROWS);
    const steps = this.view.step;
    this.traceCaption.textContent = `EPISÓDIO ${this.episode} (semente ${this.lastReset?.seed ?? '—'})${steps >= TRACE_ROWS ? `: os últimos ${TRACE_ROWS} de ${steps} passos` : ''}`;
    const rows = shown.map((v) =>
      el(
        'tr',
        {},
        el('td', { class: 'num', text: String(v.step) }),
        el('td', { text: shortAction(v.action, this.env) }),
        el('td', { class: 'num', text: v.reward === null || v.reward === undefined ? '—' : dec(v.reward, 4) }),
        el('td', { class: 'num', text: dec(v.return, 3) }),
      ),
    );
    const reason = endReason(this.view);
    if (reason) rows.push(el('tr', { class: 'st-trace-end' }, el('td', { colspan: 4, text: reason })));
    this.traceBody.replaceChildren(...rows);
    this.traceWrap.scrollTop = this.traceWrap.scrollHeight;
  }

  renderSpaces(view) {
    if (this.lastReset) {
      const r = this.lastReset;
      this.resetJson.textContent = `>>> obs, info = env.reset(seed=${r.seed})\n(\n  ${pyRepr(r.observation, true)},  # obs\n  ${pyRepr(r.info || {})},  # info\n)`;
    }
    if (this.lastStep) {
      const v = this.lastStep;
      const action = typeof v.action === 'number' ? String(v.action) : pyRepr(v.action, true);
      this.stepJson.textContent = `>>> obs, reward, terminated, truncated, info = env.step(${action})\n(\n  ${pyRepr(v.observation, true)},  # obs\n  ${pyRepr(v.reward)},  # reward\n  ${pyRepr(v.terminated)},  # terminated\n  ${pyRepr(v.truncated)},  # truncated\n  ${pyRepr(v.info || {})},  # info\n)`;
    } else {
      this.stepJson.textContent = '# ainda nenhum passo neste episódio: escolha uma ação';
    }
    this.rawJson.textContent = prettyJson(view, { digits: 4 });
  }

  updateControls() {
    const over = this.over;
    const lock = this.playing || over;
    const focusLost = this.root.contains(document.activeElement) && document.activeElement.matches('.st-action, [data-action="apply"], [data-action="policy-step"]');
    for (const b of this.actionButtons) b.disabled = lock;
    if (this.sliders) for (const s of this.sliders) s.input.disabled = lock;
    this.policyStepButton.disabled = lock;
    this.policySelect.disabled = this.playing;
    this.playButton.replaceChildren(...playLabel(this.playing, 'rodar episódio'));
    this.playButton.dataset.action = this.playing ? 'pause' : 'play';
    // A disabled button drops the keyboard focus: hand it to the next thing to press.
    if (focusLost && lock && !this.playing) this.newButton.focus();
  }

  showError(error) {
    this.error.replaceChildren(...errorContent(error));
    this.error.hidden = false;
    this.error.classList.add('form-error');
  }

  showNote(text) {
    this.error.textContent = text;
    this.error.hidden = false;
    this.error.classList.remove('form-error');
  }

  hideError() {
    this.error.hidden = true;
  }
}


/**
 * "Watch a trained policy" for a student who has none yet: trains one on the server with the
 * env's `tuned` preset for the steps the env says it needs (a few seconds), recorded as this
 * widget's, then hands the finished job to `onTrained`.
 */
class QuickTrainer {
  constructor(env, widget, onTrained) {
    this.env = env;
    this.widget = widget;
    this.onTrained = onTrained;
    this.steps = env.quick_timesteps;
    this.button = el('button', {
      type: 'button',
      dataset: { action: 'quick-train' },
      text: `Treinar um agente agora (PPO, preset ajustado, ${fmt.int(this.steps)} passos)`,
      onclick: () => this.train(),
    });
    this.status = el('p', { class: 'field-help', role: 'status', 'aria-live': 'polite' });
    this.node = el('div', { class: 'st-quick-train' }, this.button, this.status);
  }

  async train() {
    this.button.disabled = true;
    this.status.textContent = 'Enviando o treino…';
    try {
      const body = { env: this.env.id, preset: 'tuned', total_timesteps: this.steps, widget: this.widget ?? undefined };
      let job = await api('/api/jobs', { method: 'POST', body });
      while (job.status === 'queued' || job.status === 'running') {
        this.status.textContent =
          job.status === 'queued'
            ? `Treino #${job.id} na fila (posição ${job.queue_position ?? '?'}).`
            : `Treino #${job.id}: ${fmt.int(job.num_timesteps)} de ${fmt.int(job.total_timesteps)} passos.`;
        await sleep(500);
        job = await api(`/api/jobs/${job.id}`);
      }
      if (job.status !== 'finished') throw new ApiError(`O treino #${job.id} terminou como “${job.status}”${job.error ? `: ${job.error}` : ''}.`);
      this.status.textContent = `Pronto: treino #${job.id} escolhido como política. Aperte “▶ rodar episódio”.`;
      this.onTrained(job);
    } catch (error) {
      this.status.replaceChildren(...errorContent(error));
    } finally {
      this.button.disabled = false;
    }
  }
}
