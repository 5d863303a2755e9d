# expect: additional properties 'hostNetwrok' not allowed
# A misspelt key must fail, not be ignored.
hostNetwrok: false
