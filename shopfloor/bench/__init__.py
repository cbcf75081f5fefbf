"""Closed-loop evaluation: episodes judged by what physically happened (``verdict``),
campaigns over seeds, faults and models with resume (``campaign``), dataset growth from the
failures (``harvest``), a report page (``plot``) and open-loop replay of a recorded run with
another model (``replay``)."""
