// The page's style sheet, injected by main.js (the page itself is one HTML file).
export const CSS = `
* { box-sizing: border-box; }
body { margin: 0; font: 13px/1.35 system-ui, sans-serif; color: #222; background: #f6f6f4; }
header { padding: 6px 12px; background: #263238; color: #eee; display: flex; gap: 12px; align-items: baseline; }
header h1 { font-size: 15px; margin: 0; font-weight: 600; }
header .title { font-family: monospace; overflow: hidden; text-overflow: ellipsis; white-space: nowrap; }
#layout { display: grid; grid-template-columns: minmax(420px, 3fr) minmax(320px, 2fr); gap: 8px; padding: 8px; }
@media (max-width: 1250px) { #layout { grid-template-columns: minmax(0, 1fr) minmax(0, 1fr); } }
@media (max-width: 860px) { #layout { grid-template-columns: minmax(0, 1fr); } }
#stage { position: relative; background: #fff; border: 1px solid #ccc; height: 460px; }
#stage canvas { display: block; width: 100%; height: 100%; }
.label { position: absolute; top: 4px; padding: 1px 6px; background: rgba(255,255,255,.85); font-size: 12px; pointer-events: none; }
.caption { padding: 3px 2px 0; font-size: 12px; color: #444; }
#controls { display: flex; gap: 8px; align-items: center; padding: 6px 0; flex-wrap: wrap; }
#controls input[type=range] { flex: 1; min-width: 200px; }
#frame-label { font-family: monospace; min-width: 150px; }
.panel { background: #fff; border: 1px solid #ccc; padding: 6px; margin-bottom: 8px; }
.panel h2 { font-size: 13px; margin: 0 0 4px; }
canvas.chart { width: 100%; height: 170px; display: block; }
#runs-wrap { max-height: 420px; overflow-y: auto; overflow-x: hidden; }
table { border-collapse: collapse; width: 100%; font-size: 12px; table-layout: fixed; }
th, td { padding: 2px 4px; border-bottom: 1px solid #eee; text-align: left; white-space: nowrap; overflow: hidden; text-overflow: ellipsis; }
th { position: sticky; top: 0; background: #fafafa; cursor: pointer; user-select: none; }
th:hover { background: #eef1f5; }
th.num { text-align: right; }
th .arrow { color: #1f77b4; }
col.col-model { width: 52px; }
col.col-ik { width: 40px; }
col.col-searcher { width: 66px; }
col.col-seed { width: 44px; }
col.col-distance { width: 116px; }
td.id, td.motion { font-family: monospace; font-size: 11px; }
tr.run { cursor: pointer; }
tr.run:hover { background: #eef5ff; }
tr.run.selected { background: #d7e8ff; }
tr.run.compared { background: #ffe9cc; }
td.num { text-align: right; font-variant-numeric: tabular-nums; }
.legend span { display: inline-block; margin-right: 12px; }
.swatch { display: inline-block; width: 10px; height: 10px; margin-right: 4px; vertical-align: middle; }
#error { color: #b00; font-weight: 600; padding: 8px; }
.params { font-size: 12px; white-space: pre-wrap; margin-top: 4px; overflow-wrap: anywhere; }
`;
