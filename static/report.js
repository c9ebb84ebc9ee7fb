// The mini-project's report widget: a text the instructor reads and grades (aprovado or revisar,
// with a comment), and the student's past submissions with the verdicts. Every submission is
// kept; the instructor grades the newest.
// Mounted on `<div class="widget report" data-widget="report">` (src/course/widget.rs).

import { api } from './api.js';
import { gradePill } from './checklist-view.js';
import { field, FormErrors, submitting } from './form.js';
import { el, errorContent, fmt } from './ui.js';

/** The server's bounds (src/web/routes/checklist.rs), counted as it counts: characters of the trimmed text. */
const MIN_CHARS = 200;
const MAX_CHARS = 20000;

const charCount = (text) => [...text.trim()].length;

const VERDICTS = {
  aprovado: { text: 'aprovado', status: 'concluido' },
  revisar: { text: 'revisar', status: 'revisar' },
};

let mounted = 0;

export async function mount(root) {
  const uid = `rp${mounted}`;
  mounted += 1;
  const body = field({
    id: `${uid}-body`, label: 'O seu relatório', tag: 'textarea', rows: 14, maxlength: MAX_CHARS, spellcheck: 'true',
    help: 'O que você fez, os números da comparação no mesmo conjunto de episódios e o que aprendeu. Pode usar Markdown.',
  });
  const counter = el('p', { class: 'report-counter', 'aria-live': 'polite' });
  const count = () => {
    const n = charCount(body.input.value);
    counter.textContent = n < MIN_CHARS ? `${fmt.int(n)} caracteres: faltam ${fmt.int(MIN_CHARS - n)} para o mínimo de ${fmt.int(MIN_CHARS)}.` : `${fmt.int(n)} caracteres (o máximo é ${fmt.int(MAX_CHARS)}).`;
    counter.classList.toggle('short', n < MIN_CHARS);
    return n;
  };
  body.input.addEventListener('input', count);
  body.node.insertBefore(counter, body.error);
  const errors = new FormErrors({ body });
  const sent = el('p', { class: 'report-sent', role: 'status', hidden: true });
  const history = el('div', { class: 'report-history' });
  const form = el(
    'form',
    { class: 'report-form', novalidate: true, 'aria-label': 'Relatório do mini-projeto' },
    body.node,
    errors.general,
    el('div', { class: 'form-actions' }, el('button', { type: 'submit', class: 'primary', text: 'Enviar ao instrutor' })),
    sent,
  );

  const reload = async () => {
    try {
      const { reports } = await api('/api/reports');
      history.replaceChildren(...reportHistory(reports, (text) => {
        body.input.value = text;
        count();
        body.input.focus();
      }));
      return true;
    } catch (error) {
      history.replaceChildren(el('p', { class: 'form-error', role: 'alert' }, ...errorContent(error)));
      return false;
    }
  };

  form.addEventListener('submit', async (e) => {
    e.preventDefault();
    sent.hidden = true;
    const n = count();
    if (n < MIN_CHARS) {
      errors.clear();
      body.error.textContent = `Escreva pelo menos ${fmt.int(MIN_CHARS)} caracteres (agora são ${fmt.int(n)}).`;
      body.error.hidden = false;
      body.input.setAttribute('aria-invalid', 'true');
      body.input.focus();
      return;
    }
    const report = await submitting(form, errors, 'Enviando…', () => api('/api/reports', { method: 'POST', body: { body: body.input.value } }));
    if (!report) return;
    body.input.value = '';
    count();
    sent.textContent = `Enviado em ${fmt.date(report.submitted_ms)}. O instrutor vai ler e dar o parecer; ele aparece aqui embaixo.`;
    sent.hidden = false;
    root.dataset.started = 'true';
    await reload();
  });

  count();
  root.replaceChildren(form, history);
  // Without a session the form would only fail on sending: say so now, where it is read.
  if (!(await reload())) form.hidden = true;
}

/** The submissions, newest first, each with the instructor's verdict and comment once graded. */
function reportHistory(reports, reuse) {
  if (!reports.length) return [el('p', { class: 'muted', text: 'Você ainda não enviou um relatório.' })];
  return [
    el('h3', { class: 'report-history-title', text: 'Os seus envios' }),
    el(
      'ol',
      { class: 'report-list' },
      reports.map((r, i) => {
        const verdict = VERDICTS[r.verdict];
        return el(
          'li',
          { class: 'report-entry' },
          el(
            'p',
            { class: 'report-head' },
            el('strong', { text: `Enviado em ${fmt.date(r.submitted_ms)}` }),
            ' ',
            verdict ? gradePill(verdict.status, verdict.text) : gradePill('em_andamento', i === 0 ? 'aguardando o parecer' : 'sem parecer'),
          ),
          r.comment ? el('blockquote', { class: 'report-comment' }, el('p', {}, el('strong', { text: `Parecer do instrutor (${fmt.date(r.graded_ms)}): ` }), r.comment)) : null,
          el(
            'details',
            { class: 'report-body' },
            el('summary', { text: `O texto (${fmt.int(charCount(r.body))} caracteres)` }),
            el('div', { class: 'report-text', text: r.body }),
            el('button', { type: 'button', class: 'small', text: 'Usar este texto como rascunho', onclick: () => reuse(r.body) }),
          ),
        );
      }),
    ),
  ];
}
