// Form pieces shared by the sign-in, account, report, upload and instructor forms: a labelled
// field with its help and its own error line, and the errors of a request shown where the server
// says (its `field`), else above the button.

import { ApiError } from './api.js';
import { el, errorContent } from './ui.js';

/**
 * `<div class="field">` with a label, `control` (an input, select or textarea, given or made from
 * `attrs`), an optional help line and an error line, all tied by ids for screen readers.
 */
export function field({ id, label, help, control, tag = 'input', ...attrs }) {
  const input = control ?? el(tag, { id, name: id, ...attrs });
  input.id ||= id;
  const helpNode = help ? el('p', { class: 'field-help', id: `${id}-help`, text: help }) : null;
  const error = el('p', { class: 'field-error', id: `${id}-error`, role: 'alert', hidden: true });
  input.setAttribute('aria-describedby', [helpNode && `${id}-help`, `${id}-error`].filter(Boolean).join(' '));
  const node = el('div', { class: 'field' }, el('label', { for: input.id, text: label }), input, helpNode, error);
  return { node, input, error };
}

/** The errors of one form: `fields` maps the server's field names to `field()`s. */
export class FormErrors {
  constructor(fields = {}) {
    this.fields = fields;
    this.general = el('p', { class: 'form-error', role: 'alert', hidden: true });
  }

  clear() {
    this.general.hidden = true;
    for (const f of Object.values(this.fields)) {
      f.error.hidden = true;
      f.error.textContent = '';
      f.input.removeAttribute('aria-invalid');
    }
  }

  /** The server's message next to its field when the form has it, else above the button. */
  show(error) {
    const f = error instanceof ApiError && error.field ? this.fields[error.field] : null;
    if (f) {
      f.error.replaceChildren(...errorContent(error));
      f.error.hidden = false;
      f.input.setAttribute('aria-invalid', 'true');
      f.input.focus();
      return;
    }
    this.general.replaceChildren(...errorContent(error));
    this.general.hidden = false;
  }
}

/**
 * Runs `action` for a submitted form: the submit button disabled (and saying `busy`) meanwhile,
 * errors cleared first and shown after. Resolves to the action's result, or undefined on error.
 */
export async function submitting(form, errors, busy, action) {
  const button = form.querySelector('button[type="submit"]');
  const label = button?.textContent;
  if (button) {
    button.disabled = true;
    if (busy) button.textContent = busy;
  }
  errors.clear();
  try {
    return await action();
  } catch (error) {
    if (!(error instanceof ApiError)) throw error;
    errors.show(error);
    return undefined;
  } finally {
    if (button) {
      button.disabled = false;
      button.textContent = label;
    }
  }
}
