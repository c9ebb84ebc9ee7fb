// /instrutor: the instructor's panel. Sign-in with the instructor token; then the classes and their
// codes, every student's 11 items (the grader's statuses, with the instructor's overrides), one
// student's work with the override and report-grading forms, the audit log, the certificates and
// the machines that train (this server's pool, or the engine's workers, refreshed every few seconds).
// Every grade shown is the server's; a change goes through the API and is logged there.

import { api } from './api.js';
import { gradePill, itemCard, STATUSES, statusLabel } from './checklist-view.js';
import { meanStd } from './evaluation-view.js';
import { field, FormErrors, submitting } from './form.js';
import { el, errorContent, fmt, statusBadge } from './ui.js';

const root = document.getElementById('instructor-app');

const errorLine = () => el('p', { class: 'form-error', role: 'alert', hidden: true });

function showIn(node, error, prefix) {
  node.replaceChildren(...errorContent(error, prefix));
  node.hidden = false;
}

/** A table in its scrolling box: `head` the column titles (`#Passos`: a number column, right-aligned), `rows` the `<tr>`s. */
function table(head, rows, className = '') {
  return el(
    'div',
    { class: 'table-wrap' },
    el(
      'table',
      { class: `jobs-table ${className}` },
      el('thead', {}, el('tr', {}, head.map((h) => el('th', { scope: 'col', class: h.startsWith('#') ? 'num' : null, text: h.replace(/^#/, '') })))),
      el('tbody', {}, rows),
    ),
  );
}

/** How often the machines' table is read again (the workers heartbeat every second). */
const WORKERS_REFRESH_MS = 2000;

/** Audit entries listed before "show all". */
const AUDIT_SHOWN = 20;

const emptyNote = (text) => el('p', { class: 'muted', text });

/** A class code in groups of 4, easier to read aloud (students may type it with or without the spaces). */
const spacedCode = (code) => (code.length > 6 ? code.match(/.{1,4}/g).join(' ') : code);

/** Audit entries about something other than an item, by the name the server logs them under. */
const AUDIT_SUBJECTS = { 'mini-projeto/relatorio': 'Relatório do mini-projeto' };

/** An audit value: a status or verdict in words, else as stored. */
const valueText = (v) => (v ? (STATUSES.some((s) => s.id === v) ? statusLabel(v) : v) : '—');

// ---- Sign-in ----

function showSignIn(message) {
  const token = field({
    id: 'instructor-token', label: 'Token do instrutor', type: 'password', autocomplete: 'off', spellcheck: 'false', required: true,
    help: 'O valor de --instructor-token, ou o que o servidor mostrou no terminal na primeira vez que iniciou.',
  });
  const errors = new FormErrors({ token });
  const form = el(
    'form',
    { class: 'join-form instructor-sign-in', novalidate: true, 'aria-labelledby': 'instructor-sign-in-title' },
    el('h2', { id: 'instructor-sign-in-title', text: 'Entrar como instrutor' }),
    message ? el('p', { text: message }) : null,
    token.node,
    errors.general,
    el('div', { class: 'form-actions' }, el('button', { type: 'submit', class: 'primary', text: 'Entrar' })),
  );
  form.addEventListener('submit', async (e) => {
    e.preventDefault();
    const ok = await submitting(form, errors, 'Entrando…', async () => {
      await api('/api/instructor/session', { method: 'POST', body: { token: token.input.value.trim() } });
      return true;
    });
    if (ok) start();
  });
  root.replaceChildren(form);
  token.input.focus();
}

async function start() {
  try {
    const { classes } = await api('/api/instructor/classes');
    new Panel(classes).load();
  } catch (error) {
    if (error.status === 401) showSignIn();
    else root.replaceChildren(el('p', { class: 'form-error', role: 'alert' }, ...errorContent(error)));
  }
}

// ---- The panel ----

class Panel {
  constructor(classes) {
    this.classes = classes;
    this.items = [];
    this.names = new Map();
    this.filter = '';
    this.classesBox = el('div', { class: 'class-list' });
    this.gradesBox = el('div', { class: 'grades' });
    this.detail = el('section', { class: 'student-detail', id: 'aluno', 'aria-labelledby': 'aluno-title', hidden: true, tabindex: '-1' });
    this.auditBox = el('div');
    this.certificatesBox = el('div');
    this.workersBox = el('div', { 'aria-live': 'off' });
    this.classSelect = el('select', { id: 'grades-class' });
    this.classSelect.addEventListener('change', () => {
      this.filter = this.classSelect.value;
      this.loadGrades();
    });
    this.csvLink = el('a', { class: 'button', download: '', text: 'Baixar CSV' });
    const out = el('button', { type: 'button', text: 'Sair' });
    out.addEventListener('click', async () => {
      out.disabled = true;
      try {
        await api('/api/instructor/session', { method: 'DELETE' });
      } catch {
        // An expired session is signed out already.
      }
      showSignIn('Você saiu da área do instrutor.');
    });
    root.replaceChildren(
      el(
        'div',
        { class: 'instructor-bar' },
        el(
          'nav',
          { class: 'instructor-nav', 'aria-label': 'Partes do painel' },
          el('a', { href: '#turmas', text: 'Turmas' }),
          el('a', { href: '#notas', text: 'Notas' }),
          el('a', { href: '#registro', text: 'Registro' }),
          el('a', { href: '#certificados', text: 'Certificados' }),
          el('a', { href: '#maquinas', text: 'Máquinas' }),
        ),
        out,
      ),
      this.classesSection(),
      el(
        'section',
        { class: 'instructor-section', 'aria-labelledby': 'notas' },
        el('h2', { id: 'notas', text: 'Notas: alunos × itens do checklist' }),
        el('div', { class: 'grades-tools' }, el('div', { class: 'field' }, el('label', { for: 'grades-class', text: 'Turma' }), this.classSelect), this.csvLink),
        this.gradesBox,
      ),
      this.detail,
      el(
        'section',
        { class: 'instructor-section', 'aria-labelledby': 'registro' },
        el('h2', { id: 'registro', text: 'Registro de alterações' }),
        el('p', { text: 'Cada ajuste de item e cada parecer de relatório: quem, quando, o aluno, o item, antes → depois e o comentário.' }),
        el('p', { class: 'form-actions' }, el('a', { class: 'button', href: '/api/instructor/audit.csv', download: '', text: 'Baixar CSV' })),
        this.auditBox,
      ),
      el(
        'section',
        { class: 'instructor-section', 'aria-labelledby': 'certificados' },
        el('h2', { id: 'certificados', text: 'Certificados' }),
        this.certificatesBox,
      ),
      el(
        'section',
        { class: 'instructor-section', 'aria-labelledby': 'maquinas' },
        el('h2', { id: 'maquinas', text: 'Máquinas de treino' }),
        this.workersBox,
      ),
    );
  }

  async load() {
    this.showClasses();
    // The grades first: the audit log and the certificates name students by them.
    await this.loadGrades();
    await Promise.all([this.loadAudit(), this.loadCertificates(), this.loadWorkers()]);
    this.workersTimer = setInterval(() => {
      if (!document.hidden && root.contains(this.workersBox)) this.loadWorkers();
      else if (!root.contains(this.workersBox)) clearInterval(this.workersTimer);
    }, WORKERS_REFRESH_MS);
  }

  // -- Classes --

  classesSection() {
    const name = field({ id: 'class-name', label: 'Nome da nova turma', placeholder: 'ex.: Robótica, turma da manhã', maxlength: 80, required: true });
    const errors = new FormErrors({ name });
    const form = el(
      'form',
      { class: 'class-form', novalidate: true, 'aria-label': 'Criar uma turma' },
      name.node,
      el('div', { class: 'form-actions' }, el('button', { type: 'submit', class: 'primary', text: 'Criar turma' })),
      errors.general,
    );
    form.addEventListener('submit', async (e) => {
      e.preventDefault();
      const created = await submitting(form, errors, 'Criando…', () => api('/api/instructor/classes', { method: 'POST', body: { name: name.input.value.trim() } }));
      if (!created) return;
      name.input.value = '';
      await this.reloadClasses();
    });
    return el(
      'section',
      { class: 'instructor-section', 'aria-labelledby': 'turmas' },
      el('h2', { id: 'turmas', text: 'Turmas' }),
      el('p', { text: 'Cada aluno entra em /entrar com o código da turma. Fechar uma turma impede alunos novos; quem já entrou continua. Um novo código invalida o antigo.' }),
      this.classesBox,
      form,
    );
  }

  async reloadClasses() {
    try {
      ({ classes: this.classes } = await api('/api/instructor/classes'));
      this.showClasses();
    } catch (error) {
      this.classesBox.prepend(el('p', { class: 'form-error', role: 'alert' }, ...errorContent(error)));
    }
  }

  showClasses() {
    this.classesBox.replaceChildren(...this.classes.map((c) => this.classCard(c)));
    const keep = this.filter;
    this.classSelect.replaceChildren(
      el('option', { value: '', text: 'Todas as turmas' }),
      this.classes.map((c) => el('option', { value: c.id, text: `${c.name} (${c.students})` })),
    );
    this.classSelect.value = this.classes.some((c) => String(c.id) === keep) ? keep : '';
  }

  classCard(c) {
    const error = errorLine();
    const act = (path, question) => async (e) => {
      if (question && !window.confirm(question)) return;
      const button = e.currentTarget;
      button.disabled = true;
      try {
        await api(`/api/instructor/classes/${c.id}/${path}`, { method: 'POST' });
        await this.reloadClasses();
      } catch (err) {
        showIn(error, err);
        button.disabled = false;
      }
    };
    return el(
      'article',
      { class: `class-card${c.open ? '' : ' closed'}`, dataset: { classId: c.id } },
      el('h3', { class: 'class-name', text: c.name }),
      el('p', { class: 'class-code-line' }, el('span', { class: 'muted', text: 'Código' }), el('code', { class: 'class-code', text: spacedCode(c.code) })),
      el(
        'p',
        { class: 'class-facts' },
        el('span', { class: `grade-pill ${c.open ? 'grade-concluido' : 'grade-nao_iniciado'}`, text: c.open ? 'aberta' : 'fechada' }),
        ` ${c.students} ${c.students === 1 ? 'aluno' : 'alunos'}`,
        c.is_default ? el('span', { class: 'muted', text: ' · turma padrão' }) : null,
      ),
      el(
        'div',
        { class: 'class-actions' },
        el('button', { type: 'button', class: 'small', text: 'Novo código', onclick: act('rotate', `Gerar um novo código para “${c.name}”? O código ${c.code} para de funcionar; quem já entrou continua.`) }),
        c.open
          ? el('button', { type: 'button', class: 'small danger', text: 'Fechar', onclick: act('close', `Fechar “${c.name}” para alunos novos?`) })
          : el('button', { type: 'button', class: 'small', text: 'Reabrir', onclick: act('open') }),
      ),
      error,
    );
  }

  // -- Grades --

  async loadGrades() {
    const query = this.filter ? `?class=${encodeURIComponent(this.filter)}` : '';
    this.csvLink.href = `/api/instructor/grades.csv${query}`;
    try {
      const grades = await api(`/api/instructor/grades${query}`);
      this.items = grades.items;
      for (const s of grades.students) this.names.set(String(s.student.id), s.student.display_name);
      this.gradesBox.replaceChildren(...this.gradesTable(grades));
    } catch (error) {
      this.gradesBox.replaceChildren(el('p', { class: 'form-error', role: 'alert' }, ...errorContent(error, 'Não foi possível ler as notas: ')));
    }
  }

  gradesTable({ items, students }) {
    if (!students.length) return [emptyNote('Nenhum aluno nesta turma ainda.')];
    const head = el(
      'tr',
      {},
      el('th', { scope: 'col', class: 'sticky', text: 'Aluno' }),
      el('th', { scope: 'col', class: 'num', text: 'Feitos' }),
      items.map((item, i) => el('th', { scope: 'col', class: 'grade-col', title: item.title }, el('span', { 'aria-hidden': 'true', text: String(i + 1) }), el('span', { class: 'sr-only', text: `${i + 1}. ${item.title}` }))),
      el('th', { scope: 'col', text: 'Certificado' }),
    );
    const rows = students.map((s) => {
      const name = s.student.display_name;
      return el(
        'tr',
        { dataset: { student: s.student.id } },
        el(
          'th',
          { scope: 'row', class: 'sticky' },
          el('button', { type: 'button', class: 'link-button', text: name, onclick: () => this.openStudent(s.student.id) }),
          el('span', { class: 'grades-class', text: s.class_name }),
        ),
        el('td', { class: 'num', text: `${s.done}/${s.items.length}` }),
        s.items.map((g, i) => {
          const overridden = Boolean(g.override_comment);
          const label = `${name}, ${i + 1}. ${g.title}: ${g.status_label}${overridden ? ' (decidido pelo instrutor)' : ''}`;
          return el(
            'td',
            { class: `grade-cell grade-${g.status}`, dataset: { item: g.item, status: g.status } },
            el(
              'button',
              { type: 'button', class: 'grade-cell-button', title: label, 'aria-label': label, onclick: () => this.openStudent(s.student.id, g.item) },
              STATUSES.find((st) => st.id === g.status)?.mark ?? '?',
              overridden ? el('sup', { 'aria-hidden': 'true', text: '*' }) : null,
            ),
          );
        }),
        el('td', {}, s.certificate ? el('a', { href: `/certificados/${s.certificate.id}`, text: `emitido em ${fmt.date(s.certificate.issued_ms)}` }) : el('span', { class: 'muted', text: '—' })),
      );
    });
    return [
      el('div', { class: 'table-wrap grades-wrap' }, el('table', { class: 'jobs-table grades-table' }, el('thead', {}, head), el('tbody', {}, rows))),
      el(
        'div',
        { class: 'grades-legend' },
        el('p', { class: 'grades-marks' }, STATUSES.map((st) => gradePill(st.id)), el('span', { class: 'muted', text: '* decidido pelo instrutor' })),
        el('details', {}, el('summary', { text: 'Os 11 itens' }), el('ol', { class: 'grades-items' }, items.map((item) => el('li', { text: item.title })))),
      ),
    ];
  }

  // -- One student --

  async openStudent(id, item) {
    this.detail.hidden = false;
    this.detail.replaceChildren(el('p', { class: 'loading', text: 'Carregando o aluno…' }));
    this.detail.focus();
    try {
      const d = await api(`/api/instructor/students/${id}`);
      this.current = id;
      this.showStudent(d);
      const target = item && this.detail.querySelector(`#item-${CSS.escape(item)}`);
      (target ?? this.detail).scrollIntoView({ block: 'start' });
      if (target) target.querySelector('summary')?.focus();
      else this.detail.focus({ preventScroll: true });
    } catch (error) {
      this.detail.replaceChildren(el('p', { class: 'form-error', role: 'alert' }, ...errorContent(error, 'Não foi possível ler o aluno: ')));
    }
  }

  showStudent(d) {
    const close = el('button', { type: 'button', text: 'Fechar', onclick: () => { this.detail.hidden = true; this.current = null; } });
    const list = el('ol', { class: 'item-list' });
    d.items.forEach((g, i) => list.append(this.instructorCard(d.student.id, g, i)));
    this.doneCount = el('span');
    this.countDone(list);
    this.detail.replaceChildren(
      el('div', { class: 'detail-head' }, el('h2', { id: 'aluno-title', text: d.student.display_name }), close),
      el(
        'p',
        { class: 'detail-facts' },
        `${d.class.name} · entrou em ${fmt.date(d.student.created_ms)} · `,
        this.doneCount,
        ' · ',
        d.certificate ? el('a', { href: `/certificados/${d.certificate.id}`, text: 'certificado emitido' }) : 'sem certificado',
      ),
      el(
        'nav',
        { class: 'detail-nav', 'aria-label': 'Partes do aluno' },
        [['itens', 'Itens'], ['treinos', 'Treinos'], ['avaliacoes', 'Avaliações'], ['quizzes', 'Quizzes'], ['relatorios', 'Relatórios'], ['envios', 'Envios'], ['registro-aluno', 'Registro']].map(([a, t]) =>
          el('a', { href: `#aluno-${a}`, text: t }),
        ),
      ),
      el('h3', { id: 'aluno-itens', text: 'Itens' }),
      list,
      el('h3', { id: 'aluno-treinos', text: `Treinos (${d.jobs.length})` }),
      d.jobs.length
        ? table(
            ['Treino', 'Ambiente', 'Estado', '#Passos', 'Criado'],
            d.jobs.map((j) =>
              el(
                'tr',
                {},
                el('th', { scope: 'row' }, el('a', { href: `/jobs/${j.id}`, text: `#${j.id}` })),
                el('td', { text: j.env_id }),
                el('td', {}, statusBadge(j.status)),
                el('td', { class: 'num', text: `${fmt.int(j.num_timesteps)} de ${fmt.int(j.total_timesteps)}` }),
                el('td', { text: fmt.date(j.created_ms) }),
              ),
            ),
          )
        : emptyNote('Nenhum treino.'),
      el('h3', { id: 'aluno-avaliacoes', text: 'Avaliações' }),
      el('h4', { text: `Pedidas pelo aluno (${d.evaluations.length})` }),
      d.evaluations.length
        ? table(
            ['Quando', 'Treino', '#Episódios', 'Retorno', 'Sucesso', 'Ao acaso'],
            d.evaluations.map((e) =>
              el(
                'tr',
                {},
                el('td', { text: fmt.date(e.created_ms) }),
                el('td', {}, el('a', { href: `/jobs/${e.job_id}`, text: `#${e.job_id}` })),
                el('td', { class: 'num', text: fmt.int(e.n_eval_episodes) }),
                el('td', { class: 'num', text: meanStd(e.result) }),
                el('td', { class: 'num', text: fmt.pct(e.result.success_rate) }),
                el('td', { class: 'num', text: e.baseline ? meanStd(e.baseline) : '—' }),
              ),
            ),
          )
        : emptyNote('Nenhuma avaliação.'),
      el('h4', { text: `Do corretor, em episódios reservados (${d.heldout.length})` }),
      d.heldout.length
        ? table(
            ['Quando', 'Modelo', 'Ambiente', '#Episódios', 'Retorno', 'Sucesso', 'Colisões'],
            d.heldout.map((h) =>
              el(
                'tr',
                {},
                el('td', { text: fmt.date(h.created_ms) }),
                el('td', {}, h.job_id ? el('a', { href: `/jobs/${h.job_id}`, text: `treino #${h.job_id}` }) : `envio #${h.upload_id}`),
                el('td', { text: h.env_id }),
                el('td', { class: 'num', text: fmt.int(h.n_episodes) }),
                el('td', { class: 'num', text: meanStd(h.result) }),
                el('td', { class: 'num', text: fmt.pct(h.result.success_rate) }),
                el('td', { class: 'num', text: fmt.pct(h.result.collision_rate) }),
              ),
            ),
          )
        : emptyNote('Nenhuma avaliação do corretor ainda.'),
      el('h3', { id: 'aluno-quizzes', text: `Quizzes (${d.quiz_attempts.length})` }),
      d.quiz_attempts.length
        ? table(
            ['Quiz', 'Começado', 'Respondido', '#Acertos', 'Resultado'],
            d.quiz_attempts.map((a) =>
              el(
                'tr',
                {},
                el('th', { scope: 'row', text: a.quiz }),
                el('td', { text: fmt.date(a.created_ms) }),
                el('td', { text: a.submitted_ms ? fmt.date(a.submitted_ms) : 'não respondido' }),
                el('td', { class: 'num', text: a.submitted_ms ? `${a.correct} de ${a.total}` : '—' }),
                el('td', {}, a.submitted_ms ? el('span', { class: a.passed ? 'good' : 'bad', text: a.passed ? 'passou' : 'não passou' }) : '—'),
              ),
            ),
          )
        : emptyNote('Nenhuma tentativa.'),
      el('h3', { id: 'aluno-relatorios', text: `Relatórios (${d.reports.length})` }),
      d.reports.length ? el('ol', { class: 'report-list' }, d.reports.map((r, i) => this.reportEntry(r, i === 0))) : emptyNote('Nenhum relatório enviado.'),
      el('h3', { id: 'aluno-envios', text: `Envios de modelos do SB3 (${d.uploads.length})` }),
      d.uploads.length
        ? table(
            ['Arquivo', 'Ambiente', 'SB3', '#Tamanho', 'Enviado'],
            d.uploads.map((u) =>
              el(
                'tr',
                {},
                el('th', { scope: 'row', class: 'upload-name', text: `#${u.id} ${u.file_name}` }),
                el('td', { text: u.env_id }),
                el('td', { text: u.sb3_version ?? '—' }),
                el('td', { class: 'num', text: fmt.bytes(u.size_bytes) }),
                el('td', { text: fmt.date(u.created_ms) }),
              ),
            ),
          )
        : emptyNote('Nenhum envio.'),
      el('h3', { id: 'aluno-registro-aluno', text: 'Registro deste aluno' }),
      d.audit.length ? this.auditTable(d.audit, { student: false }) : emptyNote('Nenhuma alteração manual.'),
    );
  }

  /** "3 de 11 itens concluídos", from the cards on screen (an override changes one in place). */
  countDone(list) {
    const cards = list.querySelectorAll('.item-card');
    const done = [...cards].filter((c) => c.dataset.status === 'concluido').length;
    this.doneCount.textContent = `${done} de ${cards.length} itens concluídos`;
  }

  /** An item card with what the rule compared and the override form. */
  instructorCard(studentId, g, index) {
    const scores = Object.entries(g.scores ?? {});
    const status = el(
      'select',
      { id: `ov-${g.item}-status`, name: 'status' },
      el('option', { value: '', text: 'pelas regras (sem ajuste)' }),
      STATUSES.map((s) => el('option', { value: s.id, text: s.label })),
    );
    status.value = g.override_comment ? g.status : '';
    const statusField = field({ id: `ov-${g.item}-status`, label: 'Status', control: status });
    const comment = field({ id: `ov-${g.item}-comment`, label: 'Comentário', help: 'Vai para o aluno e para o registro.', maxlength: 2000, required: true, value: g.override_comment ?? '' });
    const errors = new FormErrors({ status: statusField, comment });
    const form = el(
      'form',
      { class: 'override-form', novalidate: true },
      el('div', { class: 'override-fields' }, statusField.node, comment.node),
      errors.general,
      el('div', { class: 'form-actions' }, el('button', { type: 'submit', class: 'primary', text: 'Salvar ajuste' })),
    );
    form.addEventListener('submit', async (e) => {
      e.preventDefault();
      const body = { item: g.item, status: status.value || null, comment: comment.input.value.trim() };
      const graded = await submitting(form, errors, 'Salvando…', () => api(`/api/instructor/students/${studentId}/overrides`, { method: 'POST', body }));
      if (!graded) return;
      const card = this.instructorCard(studentId, graded, index);
      form.closest('.item-card').replaceWith(card);
      this.countDone(this.detail.querySelector('.item-list'));
      card.querySelector('.override-saved').hidden = false;
      card.querySelector('details').open = true;
      this.loadGrades();
      this.loadAudit();
    });
    const extra = [
      scores.length
        ? el('dl', { class: 'facts item-scores' }, scores.map(([k, v]) => el('div', {}, el('dt', {}, el('code', { text: k })), el('dd', { text: typeof v === 'number' ? fmt.num(v) : JSON.stringify(v) }))))
        : null,
      el('details', { class: 'override' }, el('summary', { text: 'Ajustar este item' }), form, el('p', { class: 'override-saved good', role: 'status', hidden: true, text: 'Ajuste salvo e registrado.' })),
    ];
    return itemCard(g, index, { extra, headingLevel: 'h4', action: false });
  }

  reportEntry(r, newest) {
    const entry = el(
      'li',
      { class: 'report-entry' },
      el(
        'p',
        { class: 'report-head' },
        el('strong', { text: `#${r.id}, enviado em ${fmt.date(r.submitted_ms)}` }),
        ' ',
        r.verdict ? gradePill(r.verdict === 'aprovado' ? 'concluido' : 'revisar', r.verdict) : gradePill('em_andamento', 'sem parecer'),
      ),
      r.comment ? el('blockquote', { class: 'report-comment' }, el('p', {}, el('strong', { text: `Parecer (${fmt.date(r.graded_ms)}): ` }), r.comment)) : null,
      el('details', { class: 'report-body', open: newest }, el('summary', { text: `O texto (${fmt.int([...r.body].length)} caracteres)` }), el('div', { class: 'report-text', text: r.body })),
    );
    if (newest) entry.append(this.gradeForm(r));
    return entry;
  }

  gradeForm(r) {
    const name = `verdict-${r.id}`;
    const radios = ['aprovado', 'revisar'].map((v) => el('label', { class: 'check' }, el('input', { type: 'radio', name, value: v, checked: r.verdict === v }), v));
    const verdictBox = el('fieldset', { class: 'verdict-field' }, el('legend', { text: 'Parecer' }), radios);
    const verdict = { input: verdictBox, error: el('p', { class: 'field-error', role: 'alert', hidden: true }) };
    verdictBox.append(verdict.error);
    const comment = field({ id: `grade-${r.id}-comment`, label: 'Comentário para o aluno', tag: 'textarea', rows: 3, maxlength: 2000, required: true });
    comment.input.value = r.comment ?? '';
    const errors = new FormErrors({ verdict, comment });
    const form = el('form', { class: 'grade-form', novalidate: true }, verdictBox, comment.node, errors.general, el('div', { class: 'form-actions' }, el('button', { type: 'submit', class: 'primary', text: 'Salvar parecer' })));
    form.addEventListener('submit', async (e) => {
      e.preventDefault();
      const chosen = form.querySelector(`input[name="${name}"]:checked`)?.value ?? '';
      const graded = await submitting(form, errors, 'Salvando…', () => api(`/api/instructor/reports/${r.id}/grade`, { method: 'POST', body: { verdict: chosen, comment: comment.input.value.trim() } }));
      if (!graded) return;
      await this.openStudent(this.current);
      this.detail.querySelector('#aluno-relatorios')?.scrollIntoView({ block: 'start' });
      this.loadGrades();
      this.loadAudit();
    });
    return form;
  }

  // -- Audit and certificates --

  /** The audit log's rows; `student` leaves the student's column out (the panel of one student). */
  auditTable(entries, { student = true } = {}) {
    const title = (id) => this.items.find((i) => i.id === id)?.title ?? AUDIT_SUBJECTS[id] ?? id;
    const name = (owner) =>
      this.names.has(owner) ? el('button', { type: 'button', class: 'link-button nowrap', text: this.names.get(owner), onclick: () => this.openStudent(owner) }) : `aluno ${owner}`;
    return table(
      ['Quando', 'Quem', student ? 'Aluno' : null, 'Item', 'Antes → depois', 'Comentário'].filter(Boolean),
      entries.map((e) =>
        el(
          'tr',
          {},
          el('td', { class: 'nowrap', text: fmt.date(e.at_ms) }),
          el('td', { text: e.actor }),
          student ? el('td', {}, name(e.owner)) : null,
          el('td', { text: title(e.item) }),
          el('td', { class: 'nowrap', text: `${valueText(e.old_value)} → ${valueText(e.new_value)}` }),
          el('td', { class: 'audit-comment', text: e.comment }),
        ),
      ),
      'audit-table',
    );
  }

  async loadAudit({ all = false } = {}) {
    try {
      const { entries } = await api('/api/instructor/audit');
      if (!entries.length) {
        this.auditBox.replaceChildren(emptyNote('Nenhuma alteração manual ainda.'));
        return;
      }
      // The newest first; the whole log is a click (or the CSV) away.
      const shown = all ? entries : entries.slice(0, AUDIT_SHOWN);
      const more = entries.length > shown.length
        ? el('p', {}, el('button', { type: 'button', class: 'small', text: `Mostrar todas as ${entries.length} alterações`, onclick: () => this.loadAudit({ all: true }) }))
        : null;
      this.auditBox.replaceChildren(this.auditTable(shown), more ?? '');
    } catch (error) {
      this.auditBox.replaceChildren(el('p', { class: 'form-error', role: 'alert' }, ...errorContent(error)));
    }
  }

  // -- Machines --

  async loadWorkers() {
    try {
      const view = await api('/api/instructor/workers');
      const now = Date.now();
      const summary = view.engine
        ? `Treinos nas máquinas do motor distribuído ${view.engine}: ${view.workers.length} ${view.workers.length === 1 ? 'worker' : 'workers'}, ${view.capacity} ${view.capacity === 1 ? 'treino' : 'treinos'} por vez; os demais esperam na fila, em turnos entre os alunos.`
        : `Treinos neste servidor: ${view.capacity} por vez. Para usar outras máquinas, inicie o servidor com --engine e rode reforco worker em cada uma (veja o README).`;
      const delay = view.event_delay?.count
        ? el('p', { class: 'muted workers-delay', text: `Atraso dos eventos worker → servidor: média ${fmt.num(view.event_delay.mean_ms)} ms, máximo ${fmt.int(view.event_delay.max_ms)} ms (${fmt.int(view.event_delay.count)} mensagens).` })
        : null;
      const rows = view.workers.map((w) =>
        el(
          'tr',
          { dataset: { worker: w.id } },
          el('td', {}, el('code', { text: w.id })),
          el('td', { text: w.host }),
          el('td', { class: 'num', text: fmt.int(w.slots) }),
          el('td', {}, w.refused
            ? el('span', { class: 'refused', text: `bloqueado: ${w.refused}` })
            : w.jobs.length ? w.jobs.flatMap((id, i) => [i ? ', ' : null, el('a', { href: `/jobs/${id}`, text: `#${id}` })]) : el('span', { class: 'muted', text: 'livre' })),
          el('td', { class: 'num', text: view.engine ? `há ${fmt.num(Math.max(0, now - w.last_heartbeat_ms) / 1000, 2)} s` : '—' }),
        ),
      );
      this.workersBox.replaceChildren(
        el('p', { text: summary }),
        delay,
        rows.length
          ? table(['Worker', 'Máquina', '#Vagas', 'Treinando agora', '#Último sinal'], rows, 'workers-table')
          : emptyNote('Nenhum worker conectado: os treinos esperam na fila até um reforco worker se conectar ao motor.'),
      );
    } catch (error) {
      this.workersBox.replaceChildren(el('p', { class: 'form-error', role: 'alert' }, ...errorContent(error)));
    }
  }

  async loadCertificates() {
    try {
      const { certificates } = await api('/api/instructor/certificates');
      this.certificatesBox.replaceChildren(
        certificates.length
          ? table(['ID', 'Aluno', 'Turma', 'Emitido', 'Estado'], certificates.map((c) => this.certificateRow(c)), 'certificates-table')
          : emptyNote('Nenhum certificado emitido ainda.'),
      );
    } catch (error) {
      this.certificatesBox.replaceChildren(el('p', { class: 'form-error', role: 'alert' }, ...errorContent(error)));
    }
  }

  certificateRow(c) {
    let state;
    if (c.revoked_ms) {
      state = el('span', {}, gradePill('revisar', 'revogado'), ` em ${fmt.date(c.revoked_ms)}${c.revoked_reason ? `: ${c.revoked_reason}` : ''}`);
    } else {
      const reason = field({ id: `revoke-${c.id}`, label: 'Motivo (aparece na página de verificação)', maxlength: 2000, required: true });
      const errors = new FormErrors({ reason, comment: reason });
      const form = el('form', { class: 'revoke-form', novalidate: true }, reason.node, errors.general, el('div', { class: 'form-actions' }, el('button', { type: 'submit', class: 'danger', text: 'Revogar' })));
      form.addEventListener('submit', async (e) => {
        e.preventDefault();
        if (!window.confirm(`Revogar o certificado ${c.id} de ${c.display_name}? Quem abrir o link verá que ele não vale mais.`)) return;
        const revoked = await submitting(form, errors, 'Revogando…', () => api(`/api/instructor/certificates/${encodeURIComponent(c.id)}/revoke`, { method: 'POST', body: { reason: reason.input.value.trim() } }));
        if (!revoked) return;
        await this.loadCertificates();
        this.loadGrades();
      });
      state = el('div', {}, gradePill('concluido', 'válido'), el('details', { class: 'revoke' }, el('summary', { text: 'Revogar' }), form));
    }
    return el(
      'tr',
      {},
      el('th', { scope: 'row' }, el('a', { href: `/certificados/${c.id}` }, el('code', { text: c.id }))),
      el('td', { text: c.display_name }),
      el('td', { text: c.class_name }),
      el('td', { class: 'nowrap', text: fmt.date(c.issued_ms) }),
      el('td', {}, state),
    );
  }
}

start();
