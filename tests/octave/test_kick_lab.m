% test_kick_lab.m -- examples/kick_lab.m runs the lab end to end (small fminsearch budget):
% its inverse run writes the C run's file byte for byte, fminsearch lowers the objective from
% its start, and the plot is written.
addpath(getenv('DYN_OCTAVE_DIR')); addpath('examples');
if exist('OCTAVE_VERSION', 'builtin')  % headless: gnuplot's pngcairo, no display
  warning('off', 'all'); graphics_toolkit('gnuplot');
end
out = fullfile(getenv('DYN_TMP'), 'kick_lab');
[x, f, f0] = kick_lab(out, 60);
a = fileread(fullfile(out, 'inverse.mot')); b = fileread(fullfile(getenv('DYN_TMP'), 'inverse.mot'));
ok = [strcmp(a, b), f < f0, numel(x) == 9, ...
      exist(fullfile(out, 'fminsearch_vs_nominal.png'), 'file') == 2];
printf('%d passed, %d failed\n', sum(ok), sum(~ok));
if ~all(ok), exit(1); end
