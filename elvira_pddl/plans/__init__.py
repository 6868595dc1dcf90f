"""What planning a task produces, whatever the method: result records (``records``) and the check of a plan on
the full problem (``check``)."""
