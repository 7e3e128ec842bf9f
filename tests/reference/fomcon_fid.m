% Cross-check of `foadrc identify` against FOMCON's fid (not in CI: needs GNU Octave with the
% optim package and a FOMCON checkout; run tests/reference/fomcon_crosscheck.sh).
%
% The thermal log examples/data/thermal_step.csv (2.5 e^(-0.8 s)/(120 s^1.2 + 1) from rest at
% 20, unit step at t = 10 s, 5 Hz, noise sd 0.025), its known level 20 removed (FOMCON has no
% offset parameter), fitted by fid's free identification from 100 s^1.1 + 1, gain 2.5, delay 1.
% Prints FOMCON's model, its fit % (FOMCON's definition) and the time per fit.
pkg load optim
fomcon_dir = getenv('FOMCON_DIR');
addpath(genpath(fomcon_dir));
d = dlmread(getenv('THERMAL_LOG'), ',', 2, 0);
t = d(:,1); u = d(:,2); y = d(:,3) - 20;
idd = fidata(y, u, t);
G0 = fotf([100 1], [1.1 0], 2.5, 0, 1.0);
tic;
[a, na, b, nb, L, Gid] = fid(G0, {2.5, 1.0}, idd, 0, 'n', [0; 0], [], optimset('Display', 'off'));
elapsed = toc;
yid = lsim(Gid, u, t);
fit_percent = 100 * (1 - norm(y - yid) / norm(y - mean(y)));
printf('FOMCON fid: %g/(%g s^%g + %g s^%g), delay %g; fit %.3f %%; %.2f s per fit\n', ...
       b(1), a(1), na(1), a(2), na(2), L, fit_percent, elapsed);
