// Helpers shared by the pages: JSON requests (a lost session goes back to the login form) and
// text formatting. Everything is put into the page with textContent, never as HTML.
"use strict";

const crater = {
  // Chart.js options of a line chart against time since first touch (the job page's plots and
  // the study page's overlay).
  timeChartOptions(title, yTitle, legend) {
    return {
      animation: false,
      parsing: false,
      normalized: true,
      maintainAspectRatio: false,
      scales: {
        x: {type: "linear", title: {display: true, text: "t since first touch (ms)"}},
        y: {title: {display: true, text: yTitle}},
      },
      plugins: {legend, title: {display: true, text: title}},
    };
  },

  async getJson(url) {
    const response = await fetch(url, {credentials: "same-origin", cache: "no-store"});
    if (response.status === 401) {
      location.assign("/login");
      throw new Error("not logged in");
    }
    const body = await response.json();
    if (!response.ok) throw new Error(body.error || `HTTP ${response.status}`);
    return body;
  },

  async post(url) {
    const response = await fetch(url, {method: "POST", credentials: "same-origin"});
    const body = await response.json();
    if (!response.ok) throw new Error(body.error || `HTTP ${response.status}`);
    return body;
  },

  cell(row, text, className) {
    const td = row.insertCell();
    td.textContent = text;
    if (className) td.className = className;
    return td;
  },

  // A cell holding a link to `href` reading `text` (textContent, never HTML).
  linkCell(row, href, text) {
    const link = Object.assign(document.createElement("a"), {href, textContent: text});
    const td = row.insertCell();
    td.append(link);
    return td;
  },

  duration(seconds) {
    if (!(seconds >= 0)) return "–";
    if (seconds < 90) return `${seconds.toFixed(0)} s`;
    if (seconds < 5400) return `${(seconds / 60).toFixed(1)} min`;
    return `${(seconds / 3600).toFixed(1)} h`;
  },

  time(unixSeconds) {
    return unixSeconds > 0 ? new Date(unixSeconds * 1000).toLocaleString() : "–";
  },

  // A google.protobuf.Timestamp in the JSON mapping (RFC 3339 text; absent when unset).
  timestamp(text) {
    return text ? new Date(text).toLocaleString() : "–";
  },

  showError(error) {
    const p = document.getElementById("error");
    if (!p) return;
    p.textContent = error ? String(error.message || error) : "";
    p.hidden = !error;
  },

  // Numbers of the protobuf JSON mapping: 64-bit integers arrive as strings, NaN as "NaN".
  num(value) {
    return value === undefined ? 0 : Number(value);
  },
};
