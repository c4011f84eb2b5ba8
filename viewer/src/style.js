// The page's style sheet, injected by main.js (the page itself is one HTML file).
export const CSS = `
* { box-sizing: border-box; }
body { margin: 0; font: 13px/1.35 system-ui, sans-serif; color: #222; background: #f6f6f4; }
header { padding: 6px 12px; background: #263238; color: #eee; display: flex; gap: 12px; align-items: baseline; }
header h1 { font-size: 15px; margin: 0; font-weight: 600; }
header .title { font-family: monospace; overflow: hidden; text-overflow: ellipsis; white-space: nowrap; }
#layout { display: grid; grid-template-columns: minmax(420px, 3fr) minmax(320px, 2fr); gap: 8px; padding: 8px; }
#stage { position: relative; background: #fff; border: 1px solid #ccc; height: 460px; }
#stage canvas { display: block; width: 100%; height: 100%; }
.label { position: absolute; top: 4px; padding: 1px 6px; background: rgba(255,255,255,.85); font-size: 12px; pointer-events: none; }
#controls { display: flex; gap: 8px; align-items: center; padding: 6px 0; flex-wrap: wrap; }
#controls input[type=range] { flex: 1; min-width: 200px; }
#frame-label { font-family: monospace; min-width: 150px; }
.panel { background: #fff; border: 1px solid #ccc; padding: 6px; margin-bottom: 8px; }
.panel h2 { font-size: 13px; margin: 0 0 4px; }
canvas.chart { width: 100%; height: 170px; display: block; }
#runs-wrap { max-height: 320px; overflow: auto; }
table { border-collapse: collapse; width: 100%; font-size: 12px; }
th, td { padding: 2px 6px; border-bottom: 1px solid #eee; text-align: left; white-space: nowrap; }
th { position: sticky; top: 0; background: #fafafa; }
tr.run { cursor: pointer; }
tr.run:hover { background: #eef5ff; }
tr.run.selected { background: #d7e8ff; }
tr.run.compared { background: #ffe9cc; }
td.num { text-align: right; font-variant-numeric: tabular-nums; }
td.clip { max-width: 130px; overflow: hidden; text-overflow: ellipsis; }
.legend span { display: inline-block; margin-right: 12px; }
.swatch { display: inline-block; width: 10px; height: 10px; margin-right: 4px; vertical-align: middle; }
#error { color: #b00; font-weight: 600; padding: 8px; }
.params { font-family: monospace; font-size: 11px; white-space: pre-wrap; }
`;
