#Request status constants

#: The request was successfully achieved
SUCCESS = "SUCCESS"

#: The request was interupted and replaced by another one
PREEMPTED = "PREEMPTED"

#:The request failed.
FAILED = "FAILED"


