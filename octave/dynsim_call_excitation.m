function [e, msg] = dynsim_call_excitation(fn, t)
% DYNSIM_CALL_EXCITATION  Internal to dynsim_simulate: calls the excitation handle fn(t) and
% returns its error message instead of raising it, so the MEX can free the simulation first.
  msg = '';
  try
    e = fn(t);
  catch err
    e = [];
    msg = err.message;
  end
end
