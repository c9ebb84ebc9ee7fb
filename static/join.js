// /entrar: joining a class (a name and the class code), continuing on another device with the
// resume code and, once signed in, the account: a new resume code, API tokens for the student's
// own scripts, and signing out. The resume code and each token are shown once: the server keeps
// only their hashes.

import { api, me, setMe, signOut } from './api.js';
import { field, FormErrors, submitting } from './form.js';
import { copyButton, el, errorContent, fmt } from './ui.js';

const root = document.getElementById('join-app');
const heading = document.getElementById('join-heading');
const lead = document.getElementById('join-lead');

/** The page's heading and lead speak to whoever is here: someone joining, or a signed-in student. */
function titled(signedIn) {
  if (heading) heading.textContent = signedIn ? 'A sua conta' : 'Entrar na turma';
  if (lead) lead.hidden = signedIn;
  document.title = `${signedIn ? 'A sua conta' : 'Entrar'} · Reforço`;
}
const defaultCode = root.dataset.defaultCode || '';

/**
 * Where to go after joining: the `volta` query, kept only when it is a path of this site (a link
 * from elsewhere must not turn /entrar into a way to send students off to another site).
 */
function backPath() {
  const volta = new URLSearchParams(window.location.search).get('volta');
  if (!volta || !volta.startsWith('/') || volta.startsWith('//')) return null;
  try {
    const url = new URL(volta, window.location.origin);
    if (url.origin !== window.location.origin || url.pathname === '/entrar') return null;
    return url.pathname + url.search + url.hash;
  } catch {
    return null;
  }
}

const back = backPath();

function backLink(text) {
  return el('a', { class: 'button primary', href: back ?? '/', text: back ? text : 'Ir para o curso' });
}

/** A secret shown once, big enough to copy by hand, with a copy button. */
function secretBox(value, className) {
  const code = el('code', { class: className, text: value });
  return el('div', { class: 'secret' }, code, copyButton(() => value, { fallback: code }));
}

/** The resume code, just made: the one time it is shown. */
function resumeCodePanel(code, intro) {
  return el(
    'section',
    { class: 'resume-code-panel', 'aria-labelledby': 'resume-code-title' },
    el('h2', { id: 'resume-code-title', text: 'O seu código de retomada' }),
    intro ? el('p', { text: intro }) : null,
    secretBox(code, 'resume-code'),
    el(
      'p',
      { class: 'resume-code-warning' },
      el('strong', { text: 'Anote agora: é a única vez que ele aparece. ' }),
      'Com ele você continua em outro computador ou navegador (em “Já entrou antes?”, nesta página) e não perde os seus treinos, quizzes e certificado. Guarde-o como uma senha: quem tem o código entra como você.',
    ),
  );
}

// ---- Signed out: join, or continue with the resume code ----

function joinForm() {
  const name = field({ id: 'join-name', label: 'Seu nome', help: 'Como o instrutor vai ver você e como ele sai no certificado.', autocomplete: 'name', maxlength: 64, required: true });
  const code = field({
    id: 'join-code', label: 'Código da turma', value: defaultCode, autocomplete: 'off', autocapitalize: 'characters', spellcheck: 'false', required: true,
    help: defaultCode ? `O instrutor passa o código da turma; sem instrutor, use ${defaultCode}.` : 'O instrutor passa o código da turma.',
  });
  const errors = new FormErrors({ display_name: name, class_code: code });
  const form = el(
    'form',
    { class: 'join-form', novalidate: true, 'aria-labelledby': 'join-title' },
    el('h2', { id: 'join-title', text: 'Primeira vez' }),
    name.node,
    code.node,
    errors.general,
    el('div', { class: 'form-actions' }, el('button', { type: 'submit', class: 'primary', text: 'Entrar na turma' })),
  );
  form.addEventListener('submit', async (e) => {
    e.preventDefault();
    const joined = await submitting(form, errors, 'Entrando…', () =>
      api('/api/students', { method: 'POST', body: { display_name: name.input.value.trim(), class_code: code.input.value.trim() } }),
    );
    if (!joined) return;
    setMe({ student: joined.student, class: joined.class });
    showJoined(joined);
  });
  return form;
}

function resumeForm() {
  const code = field({ id: 'resume-code', label: 'Código de retomada', help: 'As 12 letras e números que apareceram quando você entrou, como K7QX-M2PA-9RTE.', autocomplete: 'off', autocapitalize: 'characters', spellcheck: 'false', required: true });
  const errors = new FormErrors({ resume_code: code });
  const form = el(
    'form',
    { class: 'join-form', novalidate: true, 'aria-labelledby': 'resume-title' },
    el('h2', { id: 'resume-title', text: 'Já entrou antes?' }),
    el('p', { class: 'field-help', text: 'Em outro computador ou navegador, continue com o código de retomada.' }),
    code.node,
    errors.general,
    el('div', { class: 'form-actions' }, el('button', { type: 'submit', text: 'Continuar' })),
  );
  form.addEventListener('submit', async (e) => {
    e.preventDefault();
    const who = await submitting(form, errors, 'Conferindo…', () => api('/api/students/resume', { method: 'POST', body: { resume_code: code.input.value.trim() } }));
    if (!who) return;
    setMe(who);
    if (back) window.location.assign(back);
    else showAccount(who, `Bem-vindo de volta, ${who.student.display_name}.`);
  });
  return form;
}

function showSignedOut() {
  titled(false);
  root.replaceChildren(el('div', { class: 'join-forms' }, joinForm(), resumeForm()));
}

function showJoined(joined) {
  titled(true);
  root.replaceChildren(
    el('p', { class: 'join-welcome' }, el('strong', { text: `Pronto, ${joined.student.display_name}: você está na ${joined.class.name}.` })),
    resumeCodePanel(joined.resume_code),
    el('p', { class: 'form-actions' }, backLink('Voltar para onde você estava')),
  );
  root.querySelector('.copy-button')?.focus();
}

// ---- Signed in: the account ----

function resumeCodeSection() {
  const slot = el('div');
  const error = el('p', { class: 'form-error', role: 'alert', hidden: true });
  const button = el('button', { type: 'button', text: 'Gerar um novo código de retomada' });
  button.addEventListener('click', async () => {
    if (!window.confirm('Gerar um novo código? O código antigo para de funcionar.')) return;
    button.disabled = true;
    error.hidden = true;
    try {
      const { resume_code: code } = await api('/api/me/resume-code', { method: 'POST' });
      slot.replaceChildren(resumeCodePanel(code, 'O código antigo não funciona mais.'));
    } catch (e) {
      error.replaceChildren(...errorContent(e));
      error.hidden = false;
    } finally {
      button.disabled = false;
    }
  });
  return el(
    'section',
    { class: 'account-section', 'aria-labelledby': 'account-resume-title' },
    el('h2', { id: 'account-resume-title', text: 'Código de retomada' }),
    el('p', { text: 'Perdeu o código que apareceu quando você entrou? Gere um novo enquanto ainda está conectado aqui; o antigo deixa de valer.' }),
    el('p', {}, button),
    error,
    slot,
  );
}

function pythonSnippet(token) {
  return `import requests

URL = "${window.location.origin}"
resposta = requests.get(URL + "/api/jobs", headers={"Authorization": "Bearer ${token}"})
print(resposta.json())`;
}

/** The new token, shown once, and how to use it from Python. */
function newTokenPanel(created) {
  const snippet = pythonSnippet(created.token);
  const pre = el('pre', { class: 'token-snippet' }, el('code', { text: snippet }));
  return el(
    'div',
    { class: 'new-token' },
    el('p', {}, el('strong', { text: `Token “${created.label}” criado. Copie agora: ele não aparece de novo.` })),
    secretBox(created.token, 'api-token'),
    el('p', { text: 'Num script ou notebook, com requests:' }),
    pre,
    copyButton(() => snippet, { label: 'Copiar o código', fallback: pre }),
    el('p', { class: 'field-help', text: 'O token age como você em toda a API, sem precisar do navegador: não o publique (num repositório, por exemplo). Se vazar, revogue-o abaixo.' }),
  );
}

function tokenRow(token, reload) {
  const revoke = el('button', { type: 'button', class: 'danger small', text: 'Revogar' });
  revoke.addEventListener('click', async () => {
    if (!window.confirm(`Revogar o token “${token.label}”? Os scripts que o usam deixam de funcionar.`)) return;
    revoke.disabled = true;
    try {
      await api(`/api/me/tokens/${token.id}`, { method: 'DELETE' });
      await reload();
    } catch (e) {
      revoke.disabled = false;
      window.alert(e.message);
    }
  });
  return el(
    'tr',
    { class: token.revoked_ms ? 'revoked' : '' },
    el('th', { scope: 'row', text: token.label }),
    el('td', { text: fmt.date(token.created_ms) }),
    el('td', { text: token.last_used_ms ? fmt.date(token.last_used_ms) : 'nunca' }),
    el('td', {}, token.revoked_ms ? `revogado em ${fmt.date(token.revoked_ms)}` : revoke),
  );
}

function tokensSection() {
  const label = field({ id: 'token-label', label: 'Para que é o token', placeholder: 'notebook do laboratório', maxlength: 64, help: 'Só um rótulo, para você reconhecer o token na lista.' });
  const errors = new FormErrors({ label });
  const created = el('div');
  const list = el('div', { class: 'token-list' });
  const reload = async () => {
    try {
      const { tokens } = await api('/api/me/tokens');
      list.replaceChildren(
        tokens.length
          ? el(
              'div',
              { class: 'table-wrap' },
              el(
                'table',
                { class: 'jobs-table tokens-table' },
                el('thead', {}, el('tr', {}, ['Rótulo', 'Criado', 'Último uso', 'Estado'].map((h) => el('th', { scope: 'col', text: h })))),
                el('tbody', {}, tokens.map((t) => tokenRow(t, reload))),
              ),
            )
          : el('p', { class: 'muted', text: 'Nenhum token ainda.' }),
      );
    } catch (e) {
      list.replaceChildren(el('p', { class: 'form-error', role: 'alert' }, ...errorContent(e, 'Não foi possível listar os tokens: ')));
    }
  };
  const form = el(
    'form',
    { class: 'token-form', novalidate: true, 'aria-label': 'Criar um token de API' },
    label.node,
    el('div', { class: 'form-actions' }, el('button', { type: 'submit', text: 'Criar token' })),
    errors.general,
  );
  form.addEventListener('submit', async (e) => {
    e.preventDefault();
    const text = label.input.value.trim();
    const token = await submitting(form, errors, 'Criando…', () => api('/api/me/tokens', { method: 'POST', body: text ? { label: text } : {} }));
    if (!token) return;
    label.input.value = '';
    created.replaceChildren(newTokenPanel(token));
    await reload();
  });
  reload();
  return el(
    'section',
    { class: 'account-section', 'aria-labelledby': 'account-tokens-title' },
    el('h2', { id: 'account-tokens-title', text: 'Tokens de API' }),
    el('p', { text: 'Para os seus scripts e notebooks falarem com o Reforço como você: treinar, ler as curvas, enviar modelos. Cada token vale até ser revogado.' }),
    form,
    created,
    list,
  );
}

function showAccount(who, greeting) {
  const out = el('button', { type: 'button', text: 'Sair' });
  out.addEventListener('click', async () => {
    out.disabled = true;
    try {
      await signOut();
    } catch (e) {
      out.disabled = false;
      window.alert(`Não foi possível sair: ${e.message}`);
    }
  });
  titled(true);
  root.replaceChildren(
    el(
      'section',
      { class: 'account-who', 'aria-label': 'Quem está conectado' },
      greeting ? el('p', { class: 'join-welcome' }, el('strong', { text: greeting })) : null,
      el('p', {}, 'Você está conectado como ', el('strong', { text: who.student.display_name }), `, na ${who.class.name} (código `, el('code', { text: who.class.code }), `), desde ${fmt.date(who.student.created_ms)}.`),
      el('p', { class: 'form-actions' }, back ? backLink('Voltar para onde você estava') : el('a', { class: 'button', href: '/progresso', text: 'Ver o seu progresso' }), out),
    ),
    resumeCodeSection(),
    tokensSection(),
  );
}

window.addEventListener('reforco:me', (e) => {
  if (!e.detail) showSignedOut();
});

me()
  .then((who) => (who ? showAccount(who) : showSignedOut()))
  .catch((error) => root.replaceChildren(el('p', { class: 'form-error', role: 'alert' }, ...errorContent(error))));
