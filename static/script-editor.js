// The student's own env (Part 3), or observation and reward over a course robot (Part 6), in
// Python syntax: the editor (CodeMirror 5, vendored in static/vendor/codemirror/, with line
// numbers, Python highlighting and the error line marked), its starting points, and the actions —
// Verificar (check_env), Passo a passo (the stepper on the script), Treinar, Comparar (the same
// training beside the lesson's envs, same seed and hyperparameters) and Baixar como Python.
// Mounted on `<div class="widget script-editor" data-widget-id data-templates data-compare
// data-preset data-env data-total-timesteps>` (`data-env`: the env whose preset every run uses) (see src/course/widget.rs).
//
// Every action first saves the code as a version on the server (an unchanged code keeps its
// version), so that what was checked, stepped or trained can always be read back; the script
// runs only on the server, in its sandbox (src/rl/script/).

import './vendor/codemirror/codemirror.js';
import './vendor/codemirror/python.js';
import { api, ApiError, envCatalog, myJobs, widgetId } from './api.js';
import { LineChart, PALETTE } from './chart.js';
import { followJob } from './live.js';
import { el, errorContent, fmt, isActive, statusBadge } from './ui.js';
import { mount as mountStepper } from './stepper.js';

const { CodeMirror } = window;

/** Where a script's error points: "linha 12, coluna 5" in a message, as the server writes it. */
const LINE_IN_TEXT = /linha (\d+)(?:, coluna (\d+))?/;

let mounted = 0;

function loadStyles() {
  if (document.querySelector('link[data-codemirror]')) return;
  document.head.append(el('link', { rel: 'stylesheet', href: '/static/vendor/codemirror/codemirror.css', dataset: { codemirror: '' } }));
}

export async function mount(root) {
  loadStyles();
  const wanted = (root.dataset.templates || '').split(/\s+/).filter(Boolean);
  const [all, envs, scripts] = await Promise.all([api('/api/scripts/templates'), envCatalog(), api('/api/scripts')]);
  const templates = wanted.map((id) => all.find((t) => t.id === id)).filter(Boolean);
  if (!templates.length) throw new Error('nenhum ponto de partida para o editor');
  const presetEnv = envs.find((e) => e.id === root.dataset.env);
  if (!presetEnv) throw new Error(`o ambiente “${root.dataset.env}” não existe neste servidor`);
  const editor = new ScriptEditor(root, {
    templates,
    compare: (root.dataset.compare || '').split(/\s+/).filter(Boolean),
    hyperparameters: presetEnv.presets[root.dataset.preset || 'course'],
    presetLabel: `preset ${root.dataset.preset || 'course'} do ${presetEnv.id}`,
    total: Number(root.dataset.totalTimesteps) || 50000,
    widget: widgetId(root),
    uid: `se${mounted++}`,
  });
  // The student's newest script of a kind this editor writes is where they left off.
  const kinds = new Set(templates.map((t) => t.kind));
  const mine = scripts.filter((s) => kinds.has(s.kind)).sort((a, b) => b.created_ms - a.created_ms);
  editor.load(mine[0] ?? templates[0], mine[0] ?? null);
  await editor.restoreJobs();
}

class ScriptEditor {
  constructor(root, o) {
    this.root = root;
    this.o = o;
    this.kind = o.templates[0].kind;
    this.saved = null; // the version view of the code as last saved
    this.marks = [];
    this.followers = new Map(); // env id → { close }
    this.build();
  }

  // ---- Building ----

  build() {
    const id = (name) => `${this.o.uid}-${name}`;
    this.templateSelect = el(
      'select',
      { id: id('template') },
      this.o.templates.map((t) => el('option', { value: t.id, text: t.title })),
    );
    const useTemplate = el('button', {
      type: 'button',
      dataset: { action: 'template' },
      text: 'Começar deste modelo',
      onclick: () => {
        const t = this.o.templates.find((x) => x.id === this.templateSelect.value);
        if (t) this.load(t, null);
      },
    });
    this.nameInput = el('input', { id: id('name'), type: 'text', maxlength: 40, spellcheck: 'false', autocomplete: 'off', class: 'se-name' });
    this.versionNote = el('span', { class: 'se-version field-help', 'aria-live': 'polite' });
    const head = el(
      'div',
      { class: 'se-head' },
      el('span', { class: 'se-field' }, el('label', { for: id('template'), text: 'Modelo' }), this.templateSelect, useTemplate),
      el('span', { class: 'se-field' }, el('label', { for: id('name'), text: 'Nome' }), this.nameInput, this.versionNote),
    );

    const box = el('div', { class: 'se-code' });
    this.cm = CodeMirror(box, {
      mode: 'python',
      lineNumbers: true,
      indentUnit: 4,
      tabSize: 4,
      indentWithTabs: false,
      gutters: ['CodeMirror-linenumbers', 'se-gutter'],
      extraKeys: { Tab: (cm) => cm.execCommand(cm.somethingSelected() ? 'indentMore' : 'insertSoftTab') },
      viewportMargin: Infinity,
      screenReaderLabel: 'Código do ambiente',
    });
    this.cm.on('change', () => this.showVersion());

    const button = (action, text, onclick, cls = '') => el('button', { type: 'button', class: cls, dataset: { action }, text, onclick: () => this.run(onclick) });
    this.checkButton = button('check', 'Verificar (check_env)', () => this.check(), 'primary');
    this.stepButton = button('step', 'Passo a passo', () => this.stepper());
    this.trainButton = button('train', 'Treinar', () => this.train([]));
    this.trainButton.dataset.start = '';
    this.compareButton = this.o.compare.length
      ? button('compare', 'Comparar', () => this.train(this.o.compare))
      : null;
    this.downloadButton = button('download', 'Baixar como Python', () => this.download());
    this.stopButton = el('button', { type: 'button', class: 'danger', dataset: { action: 'stop', stop: '' }, text: 'Parar', hidden: true, onclick: () => this.stopAll() });
    const actions = el('div', { class: 'se-actions' }, this.checkButton, this.stepButton, this.trainButton, this.compareButton, this.downloadButton, this.stopButton);

    this.status = el('p', { class: 'status-line se-status', role: 'status', 'aria-live': 'polite' });
    this.error = el('div', { class: 'se-failure', role: 'alert', hidden: true });
    this.report = el('div', { class: 'se-report', hidden: true });
    this.prints = el('details', { class: 'se-prints', hidden: true }, el('summary', { text: 'Saída do print' }), el('pre'));
    this.stepperBox = el('div', { class: 'se-stepper', hidden: true });

    this.chartBox = el('div', { class: 'se-chart', hidden: true });
    this.chart = new LineChart(this.chartBox, {
      title: 'rollout/ep_rew_mean de cada treino',
      help: `A média do retorno dos últimos episódios de treino, a cada atualização. Todos os treinos usam o ${this.o.presetLabel}, com a mesma semente.`,
      yLabel: 'ep_rew_mean',
      height: 260,
      emptyText: 'Aperte Treinar ou Comparar.',
      className: 'se-reward-chart',
    });
    // Rewards of different scripts are on different scales; how often the robot reaches the goal
    // (the host's, the same for every reward) is not.
    this.successChart = new LineChart(this.chartBox, {
      title: 'rollout/success_rate de cada treino',
      help: 'A fração dos últimos episódios de treino em que o robô chegou ao objetivo: compara recompensas diferentes com a mesma régua.',
      yLabel: 'success_rate',
      height: 200,
      className: 'se-success-chart',
    });
    this.successChart.element.hidden = true;
    this.runs = el('ul', { class: 'se-runs' });
    this.chartBox.append(this.runs);

    this.root.replaceChildren(head, box, actions, this.status, this.error, this.report, this.prints, this.chartBox, this.stepperBox);
    this.cm.refresh();
  }

  /** Puts a template or one of the student's versions in the editor. */
  load(source, version) {
    this.kind = source.kind;
    this.nameInput.value = source.name;
    this.cm.setValue(source.source);
    this.saved = version;
    this.downloadButton.disabled = this.kind !== 'env';
    this.downloadButton.title = this.kind === 'env' ? '' : 'Só um ambiente inteiro vira um arquivo do Gymnasium.';
    const t = this.o.templates.find((x) => x.kind === source.kind && (x.id === source.id || !source.id));
    if (t) this.templateSelect.value = t.id;
    this.clearMarks();
    this.showVersion();
  }

  showVersion() {
    const v = this.saved;
    const current = v && v.source === this.cm.getValue() && v.name === this.nameInput.value.trim();
    this.versionNote.textContent = v ? (current ? `versão ${v.version} (${v.env_id})` : `alterado desde a versão ${v.version}`) : 'ainda não salvo';
  }

  // ---- Actions ----

  /** Runs one action with the buttons held, showing its error. */
  async run(action) {
    const buttons = [this.checkButton, this.stepButton, this.trainButton, this.compareButton, this.downloadButton].filter(Boolean);
    const was = buttons.map((b) => b.disabled);
    buttons.forEach((b) => (b.disabled = true));
    this.error.hidden = true;
    try {
      await action();
    } catch (error) {
      this.showError(error);
    } finally {
      buttons.forEach((b, i) => (b.disabled = was[i]));
    }
  }

  /** Saves the code as a version (the same code keeps its version) and returns it. */
  async save() {
    this.status.textContent = 'Salvando…';
    const body = { name: this.nameInput.value.trim(), kind: this.kind, source: this.cm.getValue() };
    this.saved = await api('/api/scripts', { method: 'POST', body });
    this.root.dataset.envId = this.saved.env_id;
    this.showVersion();
    return this.saved;
  }

  async check() {
    const v = await this.save();
    this.status.textContent = 'Verificando…';
    const r = await api(`/api/scripts/${encodeURIComponent(v.name)}/versions/${v.version}/check`, { method: 'POST' });
    this.clearMarks();
    this.root.dataset.checked = r.ok ? 'ok' : 'failed';
    const findings = [...r.errors.map((f) => ({ ...f, level: 'error' })), ...r.warnings.map((f) => ({ ...f, level: 'warning' }))];
    const icon = r.ok ? '✓' : '✗';
    const verdict = r.ok
      ? `${icon} O check_env passou na versão ${v.version}${r.warnings.length ? `, com ${r.warnings.length} aviso(s)` : ''}: pode treinar.`
      : `${icon} O check_env encontrou problemas na versão ${v.version}: corrija antes de treinar.`;
    const items = [];
    if (r.script_error) items.push(this.findingItem({ level: 'error', check: r.script_error.code, message: r.script_error.message, location: r.script_error.location, snippet: r.script_error.snippet }));
    for (const f of findings) items.push(this.findingItem(f));
    this.report.replaceChildren(
      ...[
        el('p', { class: `se-verdict se-verdict-${r.ok ? 'ok' : 'error'}`, text: verdict }),
        items.length ? el('ul', { class: 'se-findings' }, items) : null,
        r.passed.length ? el('p', { class: 'field-help', text: `Passaram: ${r.passed.join(', ')}.` }) : null,
      ].filter(Boolean),
    );
    this.report.hidden = false;
    this.showPrints(r.prints);
    const located = [r.script_error, ...r.errors, ...r.warnings].find((f) => f?.location);
    if (located) this.markLine(located.location.line, located.message);
    this.status.textContent = r.ok ? 'Verificado.' : 'A verificação falhou.';
  }

  findingItem(f) {
    const where = f.location
      ? el('button', { type: 'button', class: 'link-button se-goto', text: `linha ${f.location.line}`, onclick: () => this.goto(f.location.line, f.location.column) })
      : null;
    return el(
      'li',
      { class: `se-finding se-${f.level}`, dataset: { check: f.check, line: f.location?.line ?? '' } },
      el('span', { class: 'se-finding-icon', 'aria-hidden': 'true', text: f.level === 'error' ? '✗' : '!' }),
      where ? [where, ': '] : null,
      el('span', { text: f.message }),
      f.snippet ? el('pre', { class: 'se-snippet', text: f.snippet }) : null,
    );
  }

  async stepper() {
    const v = await this.save();
    this.status.textContent = 'Abrindo o passo a passo…';
    const node = el('div', { class: 'widget stepper', dataset: { env: v.env_id, seed: '0', widgetId: this.o.widget ?? '' } });
    this.stepperBox.replaceChildren(el('h4', { text: `Passo a passo: ${v.env_id}` }), node);
    this.stepperBox.hidden = false;
    await mountStepper(node);
    this.status.textContent = '';
    node.scrollIntoView({ block: 'nearest', behavior: 'smooth' });
  }

  /** Trains the saved version and, for Comparar, each of `others`, with the same hyperparameters. */
  async train(others) {
    const v = await this.save();
    this.status.textContent = 'Enviando o treino…';
    const envs = [v.env_id, ...others];
    const jobs = [];
    for (const env of envs) {
      const body = { env, hyperparameters: this.o.hyperparameters, total_timesteps: this.o.total, widget: this.o.widget ?? undefined };
      try {
        jobs.push(await api('/api/jobs', { method: 'POST', body }));
      } catch (error) {
        // What started keeps running and is shown; the error says why the rest did not.
        this.showError(error);
        break;
      }
    }
    this.showJobs(jobs);
    if (jobs.length) this.root.dataset.started = 'true';
    this.status.textContent = jobs.length ? 'Treinando: as curvas aparecem a cada atualização.' : '';
  }

  /** The newest jobs this widget started, one per env: what the student saw before a reload. */
  async restoreJobs() {
    if (!this.o.widget) return;
    const jobs = await myJobs({ widget: this.o.widget, limit: 20 }).catch(() => []);
    const newest = new Map();
    for (const j of jobs) if (!newest.has(j.env_id)) newest.set(j.env_id, j);
    const scripted = jobs.filter((j) => !this.o.compare.includes(j.env_id)).slice(0, 1);
    const others = this.o.compare.map((e) => newest.get(e)).filter(Boolean);
    if (scripted.length) this.showJobs([...scripted, ...others]);
  }

  showJobs(jobs) {
    if (!jobs.length) return;
    for (const f of this.followers.values()) f.close();
    this.followers.clear();
    for (const chart of [this.chart, this.successChart]) {
      for (const id of [...chart.series.keys()]) chart.removeSeries(id);
    }
    this.successChart.element.hidden = true;
    this.runs.replaceChildren();
    this.chartBox.hidden = false;
    jobs.forEach((job, i) => this.follow(job, PALETTE[i % PALETTE.length]));
  }

  follow(job, color) {
    const key = String(job.id);
    const mine = !this.o.compare.includes(job.env_id);
    const label = mine ? `o seu: ${job.env_id}` : job.env_id;
    for (const chart of [this.chart, this.successChart]) {
      chart.addSeries(key, { label, color });
      chart.legend.hidden = false;
    }
    const badge = el('span');
    const detail = el('span', { class: 'se-run-detail' });
    const row = el(
      'li',
      { class: 'se-run', dataset: { job: key, env: job.env_id } },
      el('span', { class: 'se-swatch', style: `background:${color}`, 'aria-hidden': 'true' }),
      el('a', { href: `/jobs/${job.id}`, text: `treino ${job.id}` }),
      ` (${job.env_id}) `,
      badge,
      ' ',
      detail,
    );
    this.runs.append(row);
    const setStatus = (status, queuePosition, error) => {
      row.dataset.status = status;
      badge.replaceChildren(statusBadge(status, queuePosition));
      if (error) {
        detail.textContent = error;
        const m = mine && error.match(LINE_IN_TEXT);
        if (m) this.markLine(Number(m[1]), error);
      }
      this.updateStop();
      this.summarise();
    };
    setStatus(job.status, job.queue_position, job.error);
    const follower = followJob(job.id, {
      onReset: () => [this.chart, this.successChart].forEach((c) => c.replace(key, [], [])),
      onEvent: (e) => {
        if (e.type === 'status') setStatus(e.status, e.queue_position, e.error);
        if (e.type === 'progress') {
          const r = e.record;
          const x = r['time/total_timesteps'];
          const y = r['rollout/ep_rew_mean'];
          if (Number.isFinite(x) && Number.isFinite(y)) {
            this.chart.push(key, x, y);
            // The first and last values, for whoever reads the page's state (the browser test).
            row.dataset.points = String(Number(row.dataset.points || 0) + 1);
            row.dataset.firstReward ??= String(y);
            row.dataset.lastReward = String(y);
            if (!row.dataset.status || isActive(row.dataset.status)) detail.textContent = `${fmt.int(x)} passos, ep_rew_mean ${fmt.num(y)}`;
          }
          const success = r['rollout/success_rate'];
          if (Number.isFinite(x) && Number.isFinite(success)) {
            this.successChart.push(key, x, success);
            this.successChart.element.hidden = false;
            row.dataset.lastSuccess = String(success);
          }
        }
      },
    });
    this.followers.set(key, follower);
  }

  /** Once every run has ended: says so, and which curves coincide (the same observation and reward). */
  summarise() {
    const rows = [...this.runs.children];
    if (!rows.length || rows.some((r) => !r.dataset.status || isActive(r.dataset.status))) return;
    const [mine, ...others] = rows;
    const twin = others.find((r) => r.dataset.status === 'finished' && r.dataset.points === mine.dataset.points && r.dataset.lastReward === mine.dataset.lastReward);
    this.status.textContent = twin
      ? `Treinos terminados. A sua curva coincide com a do ${twin.dataset.env} (as duas ficam uma sobre a outra): a mesma observação e a mesma recompensa dão o mesmo treino.`
      : 'Treinos terminados.';
  }

  updateStop() {
    const active = [...this.runs.children].filter((r) => isActive(r.dataset.status));
    this.stopButton.hidden = !active.length;
  }

  async stopAll() {
    const active = [...this.runs.children].filter((r) => isActive(r.dataset.status));
    await Promise.all(active.map((r) => api(`/api/jobs/${r.dataset.job}/stop`, { method: 'POST' }).catch((e) => this.showError(e))));
  }

  async download() {
    const v = await this.save();
    const response = await api(`/api/scripts/${encodeURIComponent(v.name)}/versions/${v.version}/python`, { download: true });
    const name = /filename="([^"]+)"/.exec(response.headers.get('Content-Disposition') || '')?.[1] ?? `${v.name}.py`;
    const url = URL.createObjectURL(await response.blob());
    const a = el('a', { href: url, download: name, hidden: true });
    document.body.append(a);
    a.click();
    a.remove();
    setTimeout(() => URL.revokeObjectURL(url), 10000);
    this.status.textContent = `Baixado: ${name}. Rode com python ${name} (precisa de gymnasium e stable-baselines3).`;
  }

  // ---- Showing ----

  showError(error) {
    const script = error instanceof ApiError ? error.script : null;
    this.error.replaceChildren(
      ...[el('p', { class: 'form-error' }, ...errorContent(error)), script?.snippet ? el('pre', { class: 'se-snippet', text: script.snippet }) : null].filter(Boolean),
    );
    this.error.hidden = false;
    this.status.textContent = '';
    const line = script?.location?.line ?? Number(error.message?.match(LINE_IN_TEXT)?.[1]);
    if (Number.isFinite(line) && line > 0) this.markLine(line, error.message);
  }

  showPrints(lines) {
    this.prints.hidden = !lines?.length;
    this.prints.querySelector('pre').textContent = (lines || []).join('\n');
  }

  /** Marks line `line` (1-based) as where the error is, and shows it. */
  markLine(line, message) {
    this.clearMarks();
    const n = Math.min(Math.max(line, 1), this.cm.lineCount()) - 1;
    const handle = this.cm.addLineClass(n, 'background', 'se-error-line');
    this.cm.setGutterMarker(n, 'se-gutter', el('span', { class: 'se-marker', title: message, text: '●' }));
    this.marks.push(handle);
    this.root.dataset.errorLine = String(n + 1);
    this.cm.scrollIntoView({ line: n, ch: 0 }, 60);
  }

  clearMarks() {
    for (const h of this.marks) {
      this.cm.removeLineClass(h, 'background', 'se-error-line');
      this.cm.setGutterMarker(h, 'se-gutter', null);
    }
    this.marks = [];
    delete this.root.dataset.errorLine;
  }

  goto(line, column = 1) {
    this.cm.focus();
    this.cm.setCursor({ line: line - 1, ch: Math.max(column - 1, 0) });
  }
}
