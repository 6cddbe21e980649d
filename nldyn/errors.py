"""Error types. Every bad input raises :class:`InputError`, a ``ValueError`` whose message names the
offending input and the allowed values; the CLI prints that message on one line and exits with status 2."""


class InputError(ValueError):
    """An input (parameter, numerics option, range, file, CLI option) is not allowed.

    Every bad input raises it, from the constructors (:class:`ForcedSystem`, :class:`Parameter`,
    :class:`RunSettings`, :class:`Numerics`, :class:`Range`, ...) to every analyser, before anything is
    computed where it can be known then. The message names the offending input and the allowed values (and
    close matches for an unknown name). It is a ``ValueError``, so ``except ValueError`` catches it too; the
    command line prints the message on one line, ``nldyn: error: ...``, and exits with status 2. A run that
    diverges is a result (status or label "diverged"), not an InputError.

    Examples
    --------
    >>> import nldyn
    >>> from nldyn.models import duffing
    >>> duffing().params(delta=-1)
    Traceback (most recent call last):
        ...
    nldyn.errors.InputError: parameter 'delta' = -1 is out of range; allowed: [0, 100]
    >>> duffing().params(dleta=0.1)
    Traceback (most recent call last):
        ...
    nldyn.errors.InputError: unknown parameter 'dleta' for system 'duffing' (did you mean 'delta'?); known: ...
    >>> issubclass(nldyn.InputError, ValueError)
    True
    """
