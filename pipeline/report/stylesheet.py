"""The report's CSS: one embedded stylesheet (no external resources), screen and print."""

STYLESHEET = """
:root { --ink: #1f2328; --muted: #656d76; --line: #d8dee4; --zebra: #f6f8fa; --accent: #0b5cad;
  --pass: #1a7f37; --pass-bg: #e6f4ea; --fail: #c62828; --fail-bg: #fdecea; --none: #57606a;
  --none-bg: #eef1f4; --changed: #fff3c4; --changed-edge: #d4a72c; }
* { box-sizing: border-box; }
html { font-size: 15px; }
body { margin: 0; color: var(--ink); background: #eef1f5; line-height: 1.5;
  font-family: system-ui, -apple-system, "Segoe UI", Roboto, "Helvetica Neue", Arial, sans-serif; }
.page { max-width: 1120px; margin: 0 auto; padding: 0 1.5rem 2rem; background: #fff;
  box-shadow: 0 0 0 1px var(--line); min-height: 100vh; }
.masthead { padding: 1.8rem 0 1rem; border-bottom: 3px solid var(--accent); }
.kicker { text-transform: uppercase; letter-spacing: .08em; font-size: .75rem; color: var(--muted); }
h1 { margin: .2rem 0 .6rem; font-size: 2rem; letter-spacing: -.01em; }
.provenance { display: flex; flex-wrap: wrap; gap: .4rem 2rem; margin: 0; }
.provenance div { display: flex; gap: .5rem; align-items: baseline; }
.provenance dt { color: var(--muted); font-size: .8rem; text-transform: uppercase; letter-spacing: .05em; }
.provenance dd { margin: 0; font-weight: 600; }
.deps { list-style: none; padding: 0; margin: .6rem 0 0; display: flex; flex-wrap: wrap; gap: .35rem; }
.deps li { font-size: .78rem; background: var(--zebra); border: 1px solid var(--line); border-radius: 999px;
  padding: .05rem .6rem; }
.deps li span { color: var(--muted); }
.verdict { margin: 1.4rem 0; padding: 1.1rem 1.3rem; border-radius: 10px; border: 1px solid var(--line);
  border-left: 8px solid var(--none); background: var(--none-bg); }
.verdict.pass { border-left-color: var(--pass); background: var(--pass-bg); }
.verdict.fail { border-left-color: var(--fail); background: var(--fail-bg); }
.verdict-head { display: flex; align-items: center; gap: .8rem; }
.verdict-title { margin: 0; font-size: 1.5rem; border: 0; padding: 0; }
.tiles { display: flex; flex-wrap: wrap; gap: .8rem; margin: .9rem 0; }
.tile { background: #fff; border: 1px solid var(--line); border-top: 4px solid var(--none); border-radius: 8px;
  padding: .55rem .9rem; min-width: 13rem; }
.tile.pass { border-top-color: var(--pass); } .tile.fail { border-top-color: var(--fail); }
.tile-label { font-size: .75rem; text-transform: uppercase; letter-spacing: .05em; color: var(--muted); }
.tile-value { font-size: 1.9rem; font-weight: 700; line-height: 1.15; }
.tile.pass .tile-value { color: var(--pass); } .tile.fail .tile-value { color: var(--fail); }
.tile-sub { font-size: .85rem; color: var(--muted); }
.checks { list-style: none; padding: 0; margin: 0; }
.check { margin: .35rem 0; }
.reasons { margin: .25rem 0 .5rem 1.2rem; padding-left: 1rem; font-size: .88rem; }
.reasons li { margin: .1rem 0; }
.changed-note { margin-top: .6rem; font-size: .9rem; }
.changed-note ul { margin: .2rem 0 0; padding-left: 1.4rem; }
.muted { color: var(--muted); }
.badge { display: inline-block; font-size: .72rem; font-weight: 700; letter-spacing: .06em; border-radius: 4px;
  padding: .1rem .45rem; vertical-align: middle; color: #fff; background: var(--none); }
.badge.pass { background: var(--pass); } .badge.fail { background: var(--fail); }
.toc { margin: 1rem 0 1.5rem; padding: .8rem 1.2rem; background: var(--zebra); border-radius: 8px; }
.toc h2 { font-size: .85rem; text-transform: uppercase; letter-spacing: .06em; color: var(--muted); margin: 0 0 .3rem;
  border: 0; padding: 0; }
.toc ol { margin: 0; padding-left: 1.3rem; columns: 2; }
.toc a { color: var(--accent); text-decoration: none; } .toc a:hover { text-decoration: underline; }
.report-section { margin: 2rem 0; }
.report-section > h2 { font-size: 1.45rem; margin: 0 0 .8rem; padding-bottom: .3rem;
  border-bottom: 1px solid var(--line); }
h3 { font-size: 1.15rem; margin: 1.5rem 0 .5rem; } h4, h5, h6 { font-size: 1rem; }
code { font-family: ui-monospace, "SFMono-Regular", Menlo, Consolas, monospace; font-size: .88em;
  background: var(--zebra); padding: .05rem .3rem; border-radius: 4px; }
.table-wrap { overflow-x: auto; margin: .8rem 0 1.2rem; border: 1px solid var(--line); border-radius: 8px; }
.table-wrap.long { max-height: 30rem; overflow-y: auto; }
table { border-collapse: collapse; width: 100%; font-size: .86rem; font-variant-numeric: tabular-nums; }
th { position: sticky; top: 0; background: #24292f; color: #fff; text-align: left; font-weight: 600;
  padding: .45rem .7rem; vertical-align: bottom; }
td { padding: .32rem .7rem; border-top: 1px solid #eaeef2; }
tbody tr:nth-child(even) { background: var(--zebra); }
tbody tr:hover { background: #e7f0fb; }
td.num, th.num { text-align: right; } td.num { white-space: nowrap; }
.table-wrap.narrow { max-width: 44rem; }
td.good { color: var(--pass); font-weight: 600; } td.bad { color: #fff; background: var(--fail); font-weight: 700; }
tr.changed, tbody tr.changed:nth-child(even) { background: var(--changed);
  box-shadow: inset 4px 0 0 var(--changed-edge); }
tr.changed td:first-child { font-weight: 700; }
figure { margin: 1.2rem 0; }
figure img { display: block; width: 100%; height: auto; max-height: 92vh; object-fit: contain; background: #fff;
  border: 1px solid var(--line); border-radius: 8px; }
figcaption { font-size: .85rem; color: var(--muted); margin-top: .35rem; text-align: center; }
img.inline { max-height: 1.2em; vertical-align: middle; }
.missing-figure { color: var(--fail); font-style: italic; }
footer { margin-top: 2.5rem; padding-top: .8rem; border-top: 1px solid var(--line); font-size: .8rem;
  color: var(--muted); }
@media (max-width: 900px) {
  .page { padding: 0 .8rem 1.5rem; } th { padding: .4rem .45rem; } td { padding: .3rem .45rem; }
}
@media print {
  body { background: #fff; } .page { box-shadow: none; max-width: none; }
  .table-wrap.long { max-height: none; overflow: visible; } th { position: static; }
  .report-section, figure { break-inside: avoid-page; } .toc ol { columns: 1; }
}
"""
